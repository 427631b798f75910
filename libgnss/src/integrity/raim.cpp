#include "gnss/integrity/raim.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "gnss/integrity/chi_square.hpp"

namespace urbantoll::gnss {
namespace {

using GainMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxSatsPerEpoch>;

struct Projection {
  GainMatrix k;           // (H^T W H)^-1 H^T W: unknowns x measurements
  ResidualVector s_diag;  // diagonal of (I - H K)
};

Projection projection(const LinearSystem& s) {
  const int n = static_cast<int>(s.residuals.size());
  const int m = static_cast<int>(s.design_enu.cols());
  DesignMatrix hw = s.design_enu;
  for (int r = 0; r < n; ++r) hw.row(r) /= (s.sigmas(r) * s.sigmas(r));
  NormalMatrix nmat = s.design_enu.transpose() * hw;
  // Clock columns without rows (cannot happen for used rows, but stay regular).
  for (int c = 0; c < m; ++c)
    if (nmat(c, c) == 0.0) nmat(c, c) = 1.0;
  Eigen::LDLT<NormalMatrix> ldlt(nmat);
  Projection p;
  p.k = ldlt.solve(hw.transpose());  // m x n
  p.s_diag.resize(n);
  for (int r = 0; r < n; ++r) p.s_diag(r) = 1.0 - s.design_enu.row(r).dot(p.k.col(r));
  return p;
}

}  // namespace

GlobalTest global_test(const LinearSystem& s, double p_fa) {
  GlobalTest t;
  t.dof = s.used - s.unknowns;
  t.statistic = s.weighted_sse;
  if (t.dof <= 0) {
    t.threshold = std::numeric_limits<double>::infinity();
    t.passed = false;
    return t;
  }
  t.threshold = chi_square_quantile(1.0 - p_fa, t.dof);
  t.passed = t.statistic <= t.threshold;
  return t;
}

GlobalTest global_test(const LinearSystem& s, const IntegrityThresholds& th) {
  GlobalTest t;
  t.dof = s.used - s.unknowns;
  t.statistic = s.weighted_sse;
  if (t.dof <= 0) {
    t.threshold = std::numeric_limits<double>::infinity();
    return t;
  }
  t.threshold = th.detection_threshold(t.dof);
  t.passed = t.statistic <= t.threshold;
  return t;
}

StaticVector<double, kMaxSatsPerEpoch> normalized_residuals(const LinearSystem& s) {
  StaticVector<double, kMaxSatsPerEpoch> w;
  const int n = static_cast<int>(s.residuals.size());
  if (n == 0) return w;
  const Projection p = projection(s);
  for (int r = 0; r < n; ++r) {
    const double var_v = s.sigmas(r) * s.sigmas(r) * std::max(p.s_diag(r), 1e-12);
    w.push_back(std::fabs(s.residuals(r)) / std::sqrt(var_v));
  }
  return w;
}

namespace {
ProtectionLevels slope_levels(const LinearSystem& s, double sqrt_lambda) {
  ProtectionLevels pl;
  const int n = static_cast<int>(s.residuals.size());
  const Projection p = projection(s);
  double max_h = 0.0, max_v = 0.0;
  for (int r = 0; r < n; ++r) {
    const double sii = std::max(p.s_diag(r), 1e-12);
    const double scale = s.sigmas(r) / std::sqrt(sii);
    max_h = std::max(max_h, std::hypot(p.k(0, r), p.k(1, r)) * scale);
    max_v = std::max(max_v, std::fabs(p.k(2, r)) * scale);
  }
  pl.hpl_m = max_h * sqrt_lambda;
  pl.vpl_m = max_v * sqrt_lambda;
  pl.available = true;
  return pl;
}
}  // namespace

ProtectionLevels slope_protection_levels(const LinearSystem& s, const GlobalTest& t, double p_md) {
  if (t.dof <= 0 || !std::isfinite(t.threshold)) return ProtectionLevels{};
  return slope_levels(s, std::sqrt(noncentrality_for_missed_detection(t.threshold, t.dof, p_md)));
}

ProtectionLevels slope_protection_levels(const LinearSystem& s, const GlobalTest& t,
                                         const IntegrityThresholds& th) {
  if (t.dof <= 0 || !std::isfinite(t.threshold)) return ProtectionLevels{};
  return slope_levels(s, std::sqrt(th.missed_detection_noncentrality(t.dof)));
}

}  // namespace urbantoll::gnss
