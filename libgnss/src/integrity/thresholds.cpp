#include "gnss/integrity/thresholds.hpp"

#include <cmath>
#include <stdexcept>

#include "gnss/integrity/chi_square.hpp"

namespace urbantoll::gnss {

IntegrityThresholds::IntegrityThresholds(double p_false_alarm, double p_missed_detection)
    : p_fa_(p_false_alarm), p_md_(p_missed_detection), horizontal_k_(0.0), vertical_k_(0.0) {
  if (!(p_fa_ > 0.0 && p_fa_ < 1.0) || !(p_md_ > 0.0 && p_md_ < 1.0))
    throw std::invalid_argument("integrity probabilities must be in (0, 1)");
  horizontal_k_ = std::sqrt(-2.0 * std::log(p_md_));
  vertical_k_ = normal_quantile(1.0 - p_md_ / 2.0);
}

void IntegrityThresholds::check(int dof) {
  if (dof < 1 || dof > static_cast<int>(kMaxSatsPerEpoch)) throw std::out_of_range("dof out of range");
}

double IntegrityThresholds::detection_threshold(int dof) const {
  check(dof);
  std::call_once(threshold_once_[dof], [&] { threshold_[dof] = chi_square_quantile(1.0 - p_fa_, dof); });
  return threshold_[dof];
}

double IntegrityThresholds::missed_detection_noncentrality(int dof) const {
  const double t = detection_threshold(dof);
  std::call_once(lambda_once_[dof],
                 [&] { lambda_[dof] = noncentrality_for_missed_detection(t, dof, p_md_); });
  return lambda_[dof];
}

}  // namespace urbantoll::gnss
