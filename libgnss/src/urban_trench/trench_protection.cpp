#include "gnss/urban_trench/trench_protection.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <array>
#include <cmath>

#include "gnss/solver/wls.hpp"

namespace urbantoll::gnss {

namespace {

/// The bias a range the estimator was given may still carry.
double bias_bound_m(const TrenchSat& s, double width_m) {
  const bool nlos = s.prediction.signal_class == SignalClass::Nlos;
  const bool blocked = s.prediction.signal_class == SignalClass::Blocked;
  // Disputed: as strong as a direct signal at its elevation, so taken as one (a reflection costs
  // more than the dispute margin); the honesty of this is what the simulator checks.
  if (s.disputed) return 0.0;
  if (s.as_measured) {
    // A blocked prediction has no path: 4 W bounds every path of <= 3 reflections (2 (2W - near)).
    return nlos ? s.prediction.extra_m : (blocked ? 4.0 * width_m : 0.0);
  }
  return s.bias_bound_m;  // corrected: 3 sigma of the correction; LOS near a wall top: the NLOS path
}

}  // namespace

TrenchProtection trench_protection_level(const MeasurementSet& used, const TrenchSats& sats, double width_m,
                                         const WlsOptions& wls, double gps_tow_s, double day_of_year,
                                         const Eigen::Vector3d& position_m, double k_h, double k_v) {
  TrenchProtection out;
  // Step 1: which input satellite each range of `used` is (the stage keeps the input order).
  std::array<int, kMaxSatsPerEpoch> input_of{};
  int j = 0;
  for (std::size_t i = 0; i < sats.size() && j < static_cast<int>(used.size()); ++i)
    if (!sats[i].dropped) input_of[j++] = static_cast<int>(i);
  if (j != static_cast<int>(used.size())) return out;
  // Step 2: the linear system at the fix.
  const WlsSolution sol = solve_wls(used, wls, gps_tow_s, day_of_year, position_m);
  if (!sol.valid || sol.used < sol.unknowns) return out;
  const int n = sol.used;
  const DesignMatrix& h = sol.design_enu;
  DesignMatrix wh = h;
  for (int r = 0; r < n; ++r) wh.row(r) /= sol.sigmas(r) * sol.sigmas(r);
  const NormalMatrix normal = h.transpose() * wh;
  const NormalMatrix cov = normal.inverse();
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxSatsPerEpoch> s =
      cov * wh.transpose();  // error per unit range bias
  // Step 3: noise part and bias part.
  const Eigen::Matrix2d en = cov.topLeftCorner<2, 2>();
  const double sigma_h =
      std::sqrt(std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(en).eigenvalues()(1)));
  const double sigma_v = std::sqrt(std::max(0.0, cov(2, 2)));
  double bias_h = 0.0, bias_v = 0.0;
  for (int r = 0; r < n; ++r) {
    const double b = bias_bound_m(sats[static_cast<std::size_t>(input_of[sol.row_index[r]])], width_m);
    bias_h += std::hypot(s(0, r), s(1, r)) * b;
    bias_v += std::abs(s(2, r)) * b;
  }
  out.valid = true;
  out.hpl_m = k_h * sigma_h + bias_h;
  out.vpl_m = k_v * sigma_v + bias_v;
  return out;
}

}  // namespace urbantoll::gnss
