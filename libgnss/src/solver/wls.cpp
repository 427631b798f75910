#include "gnss/solver/wls.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "gnss/core/constants.hpp"
#include "gnss/solver/measurement_model.hpp"

namespace urbantoll::gnss {
namespace {

using StateVector = Eigen::Matrix<double, kMaxUnknowns, 1>;
using StepVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;

/// A receiver farther than this from the Earth's centre has a position the models can use
/// (the Earth's radius is 6357-6378 km): below it, elevations and atmosphere are meaningless.
constexpr double kPositionKnown_m = 6.0e6;

/// One Gauss-Newton problem: the linearisation of the enabled measurements at an estimate, and
/// the final system once converged. Terms (az/el, atmosphere, variance) persist between
/// iterations and are refreshed only while the position still moves.
class WlsProblem {
 public:
  WlsProblem(const MeasurementSet& ms, const WlsOptions& o, double gps_tow_s, double day_of_year,
             const MeasurementMask* enabled)
      : ms_(ms),
        o_(o),
        enabled_(enabled),
        gps_tow_s_(gps_tow_s),
        bdt_tow_s_(bdt_tow_s(gps_tow_s)),
        day_of_year_(day_of_year),
        n_(static_cast<int>(ms.size())) {
    clock_col_.fill(-1);
    for (int i = 0; i < n_; ++i) {
      if (!on(i)) continue;
      const int g = clock_group(ms_[i].sat.system);
      if (clock_col_[g] < 0) clock_col_[g] = unknowns_++;
    }
    nmat_.resize(unknowns_, unknowns_);
    rhs_.resize(unknowns_);
  }

  int unknowns() const { return unknowns_; }
  bool on(int i) const { return !enabled_ || (*enabled_)[i]; }

  /// Normal equations at `x`; returns the unknowns the rows observe (an unobserved clock is pinned).
  int linearise(const StateVector& x, bool position_known, bool refresh, MeasurementResults& results);
  const NormalMatrix& normal_matrix() const { return nmat_; }
  const StepVector& rhs() const { return rhs_; }
  int rows() const { return rows_; }

  /// Residuals, design matrix, clocks, covariance and DOPs at the converged estimate `x`.
  void finish(const StateVector& x, const Eigen::LDLT<NormalMatrix>& ldlt, WlsSolution& sol) const;

 private:
  void refresh_terms(int i, const Eigen::Vector3d& e, bool position_known, const Eigen::Matrix3d& enu_rot,
                     const AtmosphereSite& site);
  void report_disabled(const StateVector& x, const Geodetic& gf, const Eigen::Matrix3d& rf,
                       WlsSolution& sol) const;
  void covariance_and_dops(const Eigen::Matrix3d& rf, const Eigen::LDLT<NormalMatrix>& ldlt,
                           WlsSolution& sol) const;

  const MeasurementSet& ms_;
  const WlsOptions& o_;
  const MeasurementMask* enabled_;
  double gps_tow_s_, bdt_tow_s_, day_of_year_;
  int n_;
  std::array<int, kSystemCount> clock_col_{};  // state column of each clock group, -1 = none
  int unknowns_ = 3;
  std::array<PseudorangeTerms, kMaxSatsPerEpoch> terms_{};
  std::array<Eigen::Vector3d, kMaxSatsPerEpoch> unit_{};  // receiver-to-satellite unit vectors
  NormalMatrix nmat_;
  StepVector rhs_;
  int rows_ = 0;
  std::uint32_t observed_ = 0;  // clock groups with rows
};

void WlsProblem::refresh_terms(int i, const Eigen::Vector3d& e, bool position_known,
                               const Eigen::Matrix3d& enu_rot, const AtmosphereSite& site) {
  PseudorangeTerms& t = terms_[i];
  if (position_known) {
    const AzEl ae = azimuth_elevation(enu_rot, e);
    t.azimuth_rad = ae.azimuth_rad;
    t.elevation_rad = ae.elevation_rad;
    model_atmosphere(ms_[i], o_, site, t);
  } else {
    t = PseudorangeTerms{};
  }
  t.variance_m2 = pseudorange_variance_m2(ms_[i], o_, t.elevation_rad, t.iono_m);
}

int WlsProblem::linearise(const StateVector& x, bool position_known, bool refresh,
                          MeasurementResults& results) {
  const Eigen::Vector3d rx = x.head<3>();
  AtmosphereSite site;
  site.gps_tow_s = gps_tow_s_;
  site.bdt_tow_s = bdt_tow_s_;
  Eigen::Matrix3d enu_rot = Eigen::Matrix3d::Identity();
  // Geometry-dependent terms (az/el, ionosphere, mapping factors, weights) are refreshed while
  // the position moves by more than refresh_threshold_m; the tropospheric zenith delay depends on
  // the height and is re-evaluated at every iteration (one call per epoch, not per satellite).
  if (position_known) {
    site.receiver = ecef_to_geodetic(rx);
    if (refresh) enu_rot = ecef_to_enu_rotation(site.receiver.lat_rad, site.receiver.lon_rad);
    if (o_.troposphere) site.tropo = make_tropo_context(site.receiver, day_of_year_);
  }
  // Normal equations accumulated row by row: a row has three position entries and one clock.
  nmat_.setZero();
  rhs_.setZero();
  rows_ = 0;
  observed_ = 0;
  for (int i = 0; i < n_; ++i) {
    if (!on(i)) continue;
    const Measurement& m = ms_[i];
    const Eigen::Vector3d los = satellite_position_at_reception(m, rx) - rx;
    const double rho = los.norm();
    const Eigen::Vector3d e = los / rho;
    unit_[i] = e;
    PseudorangeTerms& t = terms_[i];
    if (refresh) {
      refresh_terms(i, e, position_known, enu_rot, site);
    } else if (o_.troposphere && !m.atmosphere_corrected) {
      t.tropo_m = tropo_delay_m(site.tropo, t);
    }
    MeasurementResult& res = results[i];
    res.azimuth_rad = t.azimuth_rad;
    res.elevation_rad = t.elevation_rad;
    res.iono_m = t.iono_m;
    res.tropo_m = t.tropo_m;
    res.below_mask = position_known && t.elevation_rad < o_.elevation_mask_rad;
    const int g = clock_group(m.sat.system);
    const int col = clock_col_[g];
    res.residual_m = pseudorange_residual_m(m, rho, x(col), t.iono_m, t.tropo_m);
    res.sigma_m = std::sqrt(t.variance_m2);
    res.used = false;
    if (res.below_mask) continue;
    const double w = 1.0 / t.variance_m2;
    const double wv = w * res.residual_m;
    // h = [-e, 1 at col]
    nmat_.topLeftCorner<3, 3>().noalias() += w * e * e.transpose();
    nmat_.block<3, 1>(0, col) -= w * e;
    nmat_(col, col) += w;
    rhs_.head<3>() -= wv * e;
    rhs_(col) += wv;
    observed_ |= 1u << g;
    ++rows_;
  }
  // A clock column without rows (its satellites all below the mask) is pinned where it is.
  int observed_unknowns = 3;
  for (int g = 0; g < kSystemCount; ++g) {
    if (clock_col_[g] < 0) continue;
    if ((observed_ >> g) & 1u) {
      ++observed_unknowns;
    } else {
      nmat_(clock_col_[g], clock_col_[g]) = 1.0;
    }
  }
  for (int c = 3; c < unknowns_; ++c) nmat_.block<1, 3>(c, 0) = nmat_.block<3, 1>(0, c).transpose();
  return observed_unknowns;
}

void WlsProblem::finish(const StateVector& x, const Eigen::LDLT<NormalMatrix>& ldlt, WlsSolution& sol) const {
  const Eigen::Vector3d rxf = x.head<3>();
  const Geodetic gf = ecef_to_geodetic(rxf);
  const Eigen::Matrix3d rf = ecef_to_enu_rotation(gf.lat_rad, gf.lon_rad);
  // The final system counts only clocks that rows observe: a constellation whose satellites are
  // all below the mask is no unknown (it would cost RAIM a degree of freedom and inflate GDOP).
  std::array<int, kMaxUnknowns> final_col;
  final_col.fill(-1);
  for (int c = 0; c < 3; ++c) final_col[c] = c;
  int final_unknowns = 3;
  for (int g = 0; g < kSystemCount; ++g)
    if (clock_col_[g] >= 0 && ((observed_ >> g) & 1u)) final_col[clock_col_[g]] = final_unknowns++;
  sol.unknowns = final_unknowns;
  sol.design_enu.setZero(rows_, final_unknowns);
  sol.residuals.resize(rows_);
  sol.sigmas.resize(rows_);
  sol.row_index.clear();
  sol.weighted_sse = 0.0;
  int r = 0;
  for (int i = 0; i < n_; ++i) {
    MeasurementResult& res = sol.results[i];
    if (!on(i) || res.below_mask) continue;
    const Measurement& m = ms_[i];
    const double rho = (satellite_position_at_reception(m, rxf) - rxf).norm();
    const int col = clock_col_[clock_group(m.sat.system)];
    res.residual_m = pseudorange_residual_m(m, rho, x(col), res.iono_m, res.tropo_m);
    res.used = true;
    sol.row_index.push_back(i);
    sol.residuals(r) = res.residual_m;
    sol.sigmas(r) = res.sigma_m;
    sol.design_enu.block<1, 3>(r, 0) = -(rf * unit_[i]).transpose();
    sol.design_enu(r, final_col[col]) = 1.0;
    sol.weighted_sse += (res.residual_m / res.sigma_m) * (res.residual_m / res.sigma_m);
    ++r;
  }
  report_disabled(x, gf, rf, sol);
  sol.position_m = rxf;
  for (int g = 0; g < kSystemCount; ++g) {
    if (clock_col_[g] >= 0 && ((observed_ >> g) & 1u)) {
      sol.clock_m[g] = x(clock_col_[g]);
      sol.clock_systems |= 1u << g;
    }
  }
  sol.clock_m[static_cast<int>(GnssSystem::Qzss)] = sol.clock_m[static_cast<int>(GnssSystem::Gps)];
  covariance_and_dops(rf, ldlt, sol);
  sol.used = rows_;
  sol.valid = sol.position_m.allFinite() && sol.dops.gdop > 0.0;
  sol.termination = sol.valid ? WlsTermination::Converged : WlsTermination::SingularGeometry;
}

// Disabled (excluded) measurements: geometry and residual at the final estimate, for reporting.
void WlsProblem::report_disabled(const StateVector& x, const Geodetic& gf, const Eigen::Matrix3d& rf,
                                 WlsSolution& sol) const {
  AtmosphereSite site;
  site.receiver = gf;
  site.tropo = o_.troposphere ? make_tropo_context(gf, day_of_year_) : TropoContext{};
  site.gps_tow_s = gps_tow_s_;
  site.bdt_tow_s = bdt_tow_s_;
  const Eigen::Vector3d rxf = x.head<3>();
  for (int i = 0; i < n_; ++i) {
    if (on(i)) continue;
    const Measurement& m = ms_[i];
    const Eigen::Vector3d los = satellite_position_at_reception(m, rxf) - rxf;
    MeasurementResult& res = sol.results[i];
    PseudorangeTerms t;
    const AzEl ae = azimuth_elevation(rf, los / los.norm());
    t.azimuth_rad = ae.azimuth_rad;
    t.elevation_rad = ae.elevation_rad;
    model_atmosphere(m, o_, site, t);
    res.azimuth_rad = t.azimuth_rad;
    res.elevation_rad = t.elevation_rad;
    res.below_mask = t.elevation_rad < o_.elevation_mask_rad;
    res.iono_m = t.iono_m;
    res.tropo_m = t.tropo_m;
    res.sigma_m = std::sqrt(pseudorange_variance_m2(m, o_, t.elevation_rad, t.iono_m));
    const int col = clock_col_[clock_group(m.sat.system)];
    res.residual_m = col >= 0 ? pseudorange_residual_m(m, los.norm(), x(col), t.iono_m, t.tropo_m) : 0.0;
    res.used = false;
  }
}

// Covariance (a-priori weights) and DOPs (unit weights), both in ENU.
void WlsProblem::covariance_and_dops(const Eigen::Matrix3d& rf, const Eigen::LDLT<NormalMatrix>& ldlt,
                                     WlsSolution& sol) const {
  const NormalMatrix q = ldlt.solve(NormalMatrix::Identity(unknowns_, unknowns_));
  sol.position_cov_enu = rf * q.topLeftCorner<3, 3>() * rf.transpose();
  const int final_unknowns = sol.unknowns;
  const NormalMatrix nu = sol.design_enu.transpose() * sol.design_enu;
  Eigen::LDLT<NormalMatrix> ldlt_u(nu);
  const NormalMatrix qu = ldlt_u.solve(NormalMatrix::Identity(final_unknowns, final_unknowns));
  if (ldlt_u.info() == Eigen::Success && qu.allFinite()) {
    sol.dops.gdop = std::sqrt(std::max(0.0, qu.trace()));
    sol.dops.pdop = std::sqrt(std::max(0.0, qu(0, 0) + qu(1, 1) + qu(2, 2)));
    sol.dops.hdop = std::sqrt(std::max(0.0, qu(0, 0) + qu(1, 1)));
    sol.dops.vdop = std::sqrt(std::max(0.0, qu(2, 2)));
  }
}

}  // namespace

const char* to_string(WlsTermination t) {
  switch (t) {
    case WlsTermination::Converged:
      return "converged";
    case WlsTermination::TooFewMeasurements:
      return "too few measurements above the elevation mask";
    case WlsTermination::SingularGeometry:
      return "singular geometry";
    case WlsTermination::NoConvergence:
      return "no convergence";
  }
  return "?";
}

WlsSolution solve_wls(const MeasurementSet& ms, const WlsOptions& o, double gps_tow_s, double day_of_year,
                      const Eigen::Vector3d& initial, const MeasurementMask* enabled) {
  WlsSolution sol;
  sol.results.resize(ms.size());
  for (auto& r : sol.results) r = MeasurementResult{};
  WlsProblem problem(ms, o, gps_tow_s, day_of_year, enabled);
  sol.unknowns = problem.unknowns();

  StateVector x = StateVector::Zero();
  x.head<3>() = initial;
  bool refresh = true;
  bool position_known = initial.norm() > kPositionKnown_m;
  for (int iter = 0; iter < o.max_iterations; ++iter) {
    const int observed_unknowns = problem.linearise(x, position_known, refresh, sol.results);
    sol.iterations = iter + 1;
    if (problem.rows() < observed_unknowns) {
      sol.termination = WlsTermination::TooFewMeasurements;
      return sol;
    }
    Eigen::LDLT<NormalMatrix> ldlt(problem.normal_matrix());
    if (ldlt.info() != Eigen::Success) {
      sol.termination = WlsTermination::SingularGeometry;
      return sol;
    }
    const StepVector dx = ldlt.solve(problem.rhs());
    if (!dx.allFinite()) {
      sol.termination = WlsTermination::SingularGeometry;
      return sol;
    }
    x.head(problem.unknowns()) += dx;
    const double step = dx.head<3>().norm();
    refresh = step > o.refresh_threshold_m;
    if (!position_known && x.head<3>().norm() > kPositionKnown_m) {
      position_known = true;
      refresh = true;
    }
    if (step < o.convergence_m && position_known && !refresh) {
      problem.finish(x, ldlt, sol);
      return sol;
    }
  }
  sol.termination = WlsTermination::NoConvergence;
  return sol;
}

}  // namespace urbantoll::gnss
