// The vehicle's antenna height above the map's nominal road surface, learned from its own
// well-determined fixes (OSM has no road heights): a running median that restarts when it is wrong.
#pragma once

#include <array>

namespace urbantoll::gnss {

class RoadHeightLearner {
 public:
  /// `initial_m`: the guess before any sample (a car roof's antenna height); `samples_needed`:
  /// how many samples make the median trusted (a test for candidates).
  RoadHeightLearner(double initial_m, int samples_needed);

  void add(double above_road_m);
  bool known() const { return count_ >= needed_; }
  /// The median of the samples kept (the initial guess without any).
  double offset_m() const { return offset_m_; }
  /// An epoch where candidates were on the road but every one failed the height test: after
  /// kWrongEpochs of them in a row the learned height is dropped (it was learned from bad fixes).
  void note_epoch(bool rejected_by_height_only);
  void reset();

 private:
  // 31 samples: a median robust to 15 bad fixes, over half a minute at 1 Hz.
  static constexpr int kWindow = 31;
  // 5 epochs: one bad epoch is noise, five in a row (with the road's candidates inside their
  // segments) is a wrong height.
  static constexpr int kWrongEpochs = 5;
  std::array<double, kWindow> samples_{};
  int count_ = 0, next_ = 0, needed_, wrong_epochs_ = 0;
  double initial_m_, offset_m_;
};

}  // namespace urbantoll::gnss
