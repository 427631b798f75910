// Receiver autonomous integrity monitoring on a linearised solution: chi-square global test, Baarda
// normalised residuals for exclusion, and slope-method horizontal/vertical protection levels.
#pragma once

#include "gnss/integrity/linear_system.hpp"
#include "gnss/integrity/protection_levels.hpp"
#include "gnss/integrity/thresholds.hpp"

namespace urbantoll::gnss {

struct GlobalTest {
  int dof = 0;             // redundancy: used measurements - unknowns
  double statistic = 0.0;  // weighted SSE
  double threshold = 0.0;  // chi2 quantile at 1 - p_fa (infinite when dof = 0)
  bool passed = false;
};
GlobalTest global_test(const LinearSystem& s, double p_fa);
/// Same, with the threshold taken from a precomputed table (the per-epoch path).
GlobalTest global_test(const LinearSystem& s, const IntegrityThresholds& t);

/// |v_i| / sigma(v_i) for each used row (same order as s.row_index); sigma(v) from the residual
/// covariance Sigma - H (H^T W H)^-1 H^T.
StaticVector<double, kMaxSatsPerEpoch> normalized_residuals(const LinearSystem& s);

/// Slope method: PL = max_i slope_i * sqrt(lambda), lambda the non-centrality reaching p_md at
/// the detection threshold of the global test.
ProtectionLevels slope_protection_levels(const LinearSystem& s, const GlobalTest& t, double p_md);
ProtectionLevels slope_protection_levels(const LinearSystem& s, const GlobalTest& t,
                                         const IntegrityThresholds& th);

}  // namespace urbantoll::gnss
