#include "gnss/map_aided/road_height.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::gnss {

RoadHeightLearner::RoadHeightLearner(double initial_m, int samples_needed)
    : needed_(std::clamp(samples_needed, 1, kWindow)), initial_m_(initial_m), offset_m_(initial_m) {}

void RoadHeightLearner::add(double above_road_m) {
  if (!std::isfinite(above_road_m)) return;
  samples_[next_] = above_road_m;
  next_ = (next_ + 1) % kWindow;
  count_ = std::min(count_ + 1, kWindow);
  std::array<double, kWindow> v = samples_;
  std::nth_element(v.begin(), v.begin() + count_ / 2, v.begin() + count_);
  offset_m_ = v[count_ / 2];
}

void RoadHeightLearner::note_epoch(bool rejected_by_height_only) {
  wrong_epochs_ = rejected_by_height_only ? wrong_epochs_ + 1 : 0;
  if (wrong_epochs_ >= kWrongEpochs) reset();
}

void RoadHeightLearner::reset() {
  count_ = next_ = wrong_epochs_ = 0;
  offset_m_ = initial_m_;
}

}  // namespace urbantoll::gnss
