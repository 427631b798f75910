// Integrity thresholds per redundancy 1..64, each computed once on first use (thread-safe): the
// chi-square detection threshold at 1 - Pfa and the non-centrality reaching Pmd.
#pragma once

#include <array>
#include <mutex>

#include "gnss/obs/observation.hpp"

namespace urbantoll::gnss {

class IntegrityThresholds {
 public:
  IntegrityThresholds(double p_false_alarm, double p_missed_detection);

  double p_false_alarm() const { return p_fa_; }
  double p_missed_detection() const { return p_md_; }
  /// Chi-square quantile at 1 - Pfa for `dof` degrees of freedom (dof in [1, 64]).
  double detection_threshold(int dof) const;
  /// Non-centrality lambda with P(chi2(dof, lambda) <= threshold) = Pmd.
  double missed_detection_noncentrality(int dof) const;
  /// Fault-free multipliers at Pmd: horizontal (Rayleigh, on the major semi-axis sigma) and
  /// vertical (two-sided normal), for protection levels from a covariance.
  double horizontal_multiplier() const { return horizontal_k_; }
  double vertical_multiplier() const { return vertical_k_; }

 private:
  static void check(int dof);

  double p_fa_, p_md_;
  double horizontal_k_, vertical_k_;
  mutable std::array<std::once_flag, kMaxSatsPerEpoch + 1> threshold_once_;
  mutable std::array<std::once_flag, kMaxSatsPerEpoch + 1> lambda_once_;
  mutable std::array<double, kMaxSatsPerEpoch + 1> threshold_{};
  mutable std::array<double, kMaxSatsPerEpoch + 1> lambda_{};
};

}  // namespace urbantoll::gnss
