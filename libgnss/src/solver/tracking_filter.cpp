#include "gnss/solver/tracking_filter.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/integrity/filter_protection.hpp"
#include "gnss/solver/measurement_model.hpp"

namespace urbantoll::gnss {
namespace {

constexpr int kPos = 0, kVel = 3, kClk = 6, kDrift = 6 + kSystemCount;
constexpr double kUnknownClockVar_m2 = 1e12;  // a clock no measurement has seen yet: unconstrained
// Start: velocity and clocks known to 30 m(/s) (a car, and the clock from the single-epoch fix),
// clock drift to 1 km/s (a TCXO's drift in range units before the first Doppler).
constexpr double kStartVelocitySigma_mps = 30.0;
constexpr double kStartClockSigma_m = 30.0;
constexpr double kStartDriftSigma_mps = 1000.0;
// Independent part of each constellation's clock random walk (inter-system bias drift) [m^2/s].
constexpr double kInterSystemClockVar_m2ps = 0.01;
// A clock (re)aligned on the median innovation is known to this sigma (NLOS in the median).
constexpr double kAlignedClockSigma_m = 50.0;
// Huber weights for the first iterations (a convex start), Tukey's biweight after.
constexpr int kHuberIterations = 2;
// Gauss-Newton stops once the position step is below 1 mm, after at least this many iterations.
constexpr int kMinIterations = 3;
constexpr double kConvergence_m = 1e-3;
// A measurement counts as accepted when its Tukey weight exceeds one half.
constexpr double kAcceptedWeight = 0.5;

double huber_weight(double u, double k) {
  const double a = std::fabs(u);
  return a <= k ? 1.0 : k / a;
}

double tukey_weight(double u, double c) {
  const double a = std::fabs(u) / c;
  if (a >= 1.0) return 0.0;
  const double t = 1.0 - a * a;
  return t * t;
}

}  // namespace

std::string TrackingFilterOptions::validate() const {
  if (!(accel_sigma_horizontal_mps2 > 0.0) || !(accel_sigma_vertical_mps2 > 0.0))
    return "tracking: acceleration sigmas must be > 0";
  if (!(clock_sigma_m_per_sqrt_s > 0.0) || !(drift_sigma_mps_per_sqrt_s > 0.0))
    return "tracking: clock and drift sigmas must be > 0";
  if (!(doppler_sigma_mps > 0.0) || !(doppler_cn0_decade_db > 0.0))
    return "tracking: doppler_sigma_mps and doppler_cn0_decade_db must be > 0";
  if (!(huber_k > 0.0) || !(tukey_c > 0.0)) return "tracking: huber_k and tukey_c must be > 0";
  if (iterations < 1) return "tracking: iterations must be >= 1";
  if (!(max_gap_s > 0.0)) return "tracking: max_gap_s must be > 0";
  if (!(clock_jump_m > 0.0)) return "tracking: clock_jump_m must be > 0";
  if (!(error_correlation_time_s >= 0.0)) return "tracking: error_correlation_time_s must be >= 0";
  return {};
}

TrackingFilter::TrackingFilter(TrackingFilterOptions options) : options_(options) {}

void TrackingFilter::initialize(const GpsTime& t, const PositionSolution& fix,
                                const Eigen::Matrix3d& position_cov_ecef) {
  x_.setZero();
  p_.setZero();
  x_.segment<3>(kPos) = fix.position_m;
  p_.block<3, 3>(kPos, kPos) = position_cov_ecef;
  for (int i = 0; i < 3; ++i) p_(kVel + i, kVel + i) = kStartVelocitySigma_mps * kStartVelocitySigma_mps;
  clock_known_ = 0;
  for (int g = 0; g < kSystemCount; ++g) {
    if (fix.clock_systems & (1u << g)) {
      x_(kClk + g) = fix.clock_m[g];
      p_(kClk + g, kClk + g) = kStartClockSigma_m * kStartClockSigma_m;
      clock_known_ |= 1u << g;
    } else {
      p_(kClk + g, kClk + g) = kUnknownClockVar_m2;
    }
  }
  p_(kDrift, kDrift) = kStartDriftSigma_mps * kStartDriftSigma_mps;
  t_ = t;
  initialized_ = true;
}

void TrackingFilter::predict(double dt) {
  Covariance f = Covariance::Identity();
  f.block<3, 3>(kPos, kVel) = Eigen::Matrix3d::Identity() * dt;
  for (int g = 0; g < kSystemCount; ++g) f(kClk + g, kDrift) = dt;
  x_ = f * x_;
  p_ = f * p_ * f.transpose();
  add_process_noise(dt);
}

void TrackingFilter::add_process_noise(double dt) {
  const Geodetic geo = ecef_to_geodetic(x_.segment<3>(kPos));
  const Eigen::Matrix3d r = ecef_to_enu_rotation(geo.lat_rad, geo.lon_rad);
  const Eigen::Vector3d q_enu(options_.accel_sigma_horizontal_mps2 * options_.accel_sigma_horizontal_mps2,
                              options_.accel_sigma_horizontal_mps2 * options_.accel_sigma_horizontal_mps2,
                              options_.accel_sigma_vertical_mps2 * options_.accel_sigma_vertical_mps2);
  const Eigen::Matrix3d q = r.transpose() * q_enu.asDiagonal() * r;
  p_.block<3, 3>(kPos, kPos) += q * (dt * dt * dt / 3.0);
  p_.block<3, 3>(kPos, kVel) += q * (dt * dt / 2.0);
  p_.block<3, 3>(kVel, kPos) += q * (dt * dt / 2.0);
  p_.block<3, 3>(kVel, kVel) += q * dt;
  // One oscillator drives every constellation's clock: common noise, plus a small independent part.
  const double sc2 = options_.clock_sigma_m_per_sqrt_s * options_.clock_sigma_m_per_sqrt_s;
  const double sd2 = options_.drift_sigma_mps_per_sqrt_s * options_.drift_sigma_mps_per_sqrt_s;
  for (int g = 0; g < kSystemCount; ++g) {
    if (!(clock_known_ & (1u << g))) continue;
    for (int h = 0; h < kSystemCount; ++h) {
      if (!(clock_known_ & (1u << h))) continue;
      p_(kClk + g, kClk + h) +=
          sc2 * dt + sd2 * dt * dt * dt / 3.0 + (g == h ? kInterSystemClockVar_m2ps * dt : 0.0);
    }
    p_(kClk + g, kDrift) += sd2 * dt * dt / 2.0;
    p_(kDrift, kClk + g) += sd2 * dt * dt / 2.0;
  }
  p_(kDrift, kDrift) += sd2 * dt;
}

double TrackingFilter::pr_residual(const Measurement& m, const MeasurementResult& model, const State& x,
                                   Eigen::Vector3d* e_out) const {
  const Eigen::Vector3d los = satellite_position_at_reception(m, x.segment<3>(kPos)) - x.segment<3>(kPos);
  const double rho = los.norm();
  if (e_out) *e_out = los / rho;
  return pseudorange_residual_m(m, rho, x(kClk + clock_group(m.sat.system)), model.iono_m, model.tropo_m);
}

// Clock initialisation and jump handling: the median innovation per constellation.
void TrackingFilter::align_clocks(const MeasurementSet& ms, const MeasurementResults& models,
                                  const StaticVector<bool, kMaxSatsPerEpoch>& usable) {
  const int n = static_cast<int>(ms.size());
  for (int g = 0; g < kSystemCount; ++g) {
    StaticVector<double, kMaxSatsPerEpoch> inn;
    for (int i = 0; i < n; ++i)
      if (usable[i] && clock_group(ms[i].sat.system) == g)
        inn.push_back(pr_residual(ms[i], models[i], x_, nullptr));
    if (inn.empty()) continue;
    std::sort(inn.begin(), inn.end());
    const double med = inn[inn.size() / 2];
    const bool known = clock_known_ & (1u << g);
    if (!known || std::fabs(med) > options_.clock_jump_m) {
      x_(kClk + g) += med;
      p_.row(kClk + g).setZero();
      p_.col(kClk + g).setZero();
      p_(kClk + g, kClk + g) = kAlignedClockSigma_m * kAlignedClockSigma_m + (known ? med * med : 0.0);
      clock_known_ |= 1u << g;
    }
  }
}

// Iterated update (Gauss-Newton on the MAP cost) with Huber, then Tukey weights; false when the
// information matrix is singular.
bool TrackingFilter::iterate(const MeasurementSet& ms, const MeasurementResults& models,
                             const WlsOptions& wls, const StaticVector<bool, kMaxSatsPerEpoch>& usable,
                             StaticVector<double, kMaxSatsPerEpoch>& w_pr,
                             StaticVector<double, kMaxSatsPerEpoch>& w_dop) {
  const int n = static_cast<int>(ms.size());
  const State x_prior = x_;
  Eigen::LDLT<Covariance> prior_ldlt(p_);
  if (prior_ldlt.info() != Eigen::Success) return false;
  const Covariance p_inv = prior_ldlt.solve(Covariance::Identity());
  State x = x_prior;
  Covariance info = p_inv;
  for (int it = 0; it < options_.iterations; ++it) {
    info = p_inv;
    State b = -p_inv * (x - x_prior);
    for (int i = 0; i < n; ++i) {
      w_pr[i] = 0.0;
      w_dop[i] = 0.0;
      if (!usable[i]) continue;
      const Measurement& m = ms[i];
      const int g = clock_group(m.sat.system);
      Eigen::Vector3d e;
      const double r = pr_residual(m, models[i], x, &e);
      const double sigma = models[i].sigma_m;
      const double u = r / sigma;
      const double w =
          it < kHuberIterations ? huber_weight(u, options_.huber_k) : tukey_weight(u, options_.tukey_c);
      w_pr[i] = w;
      if (w > 0.0) {
        // h = [-e at position, 1 at the group clock]: four non-zeros, accumulated directly.
        const double wr = w / (sigma * sigma);
        const int c = kClk + g;
        info.block<3, 3>(kPos, kPos).noalias() += wr * e * e.transpose();
        info.block<3, 1>(kPos, c) -= wr * e;
        info.block<1, 3>(c, kPos) -= wr * e.transpose();
        info(c, c) += wr;
        b.segment<3>(kPos) -= wr * r * e;
        b(c) += wr * r;
      }
      if (m.doppler_hz != 0.0 && m.carrier_freq_hz > 0.0) {
        const SatelliteAtReception s = satellite_at_reception(m, x.segment<3>(kPos));
        const double rate = geometric_range_rate_mps(s, e, x.segment<3>(kPos), x.segment<3>(kVel));
        const double rd =
            observed_range_rate_mps(m) - (rate + x(kDrift) - kSpeedOfLight_mps * m.sat_clock_drift_sps);
        const double cn0 = m.cn0_dbhz > 0.0 ? m.cn0_dbhz : wls.cn0_ref_dbhz;
        const double sd = options_.doppler_sigma_mps * std::pow(10.0, std::max(0.0, wls.cn0_ref_dbhz - cn0) /
                                                                          options_.doppler_cn0_decade_db);
        const double ud = rd / sd;
        const double wd =
            it < kHuberIterations ? huber_weight(ud, options_.huber_k) : tukey_weight(ud, options_.tukey_c);
        w_dop[i] = wd;
        if (wd > 0.0) {
          const double wr = wd / (sd * sd);
          info.block<3, 3>(kVel, kVel).noalias() += wr * e * e.transpose();
          info.block<3, 1>(kVel, kDrift) -= wr * e;
          info.block<1, 3>(kDrift, kVel) -= wr * e.transpose();
          info(kDrift, kDrift) += wr;
          b.segment<3>(kVel) -= wr * rd * e;
          b(kDrift) += wr * rd;
        }
      }
    }
    Eigen::LDLT<Covariance> ldlt(info);
    if (ldlt.info() != Eigen::Success) return false;
    const State dx = ldlt.solve(b);
    if (!dx.allFinite()) return false;
    x += dx;
    if (dx.head<3>().norm() < kConvergence_m && it >= kMinIterations) break;
  }
  x_ = x;
  p_ = info.ldlt().solve(Covariance::Identity());
  p_ = 0.5 * (p_ + p_.transpose()).eval();
  return true;
}

// Consistency of the accepted pseudoranges at the estimate, and the protection levels: the
// fault-free term from the posterior covariance plus the largest position error one accepted
// pseudorange could cause with a bias just inside the acceptance bound (undetected NLOS) - the
// filter's counterpart of the slope method.
void TrackingFilter::assess(const MeasurementSet& ms, const MeasurementResults& models,
                            const StaticVector<bool, kMaxSatsPerEpoch>& usable,
                            const StaticVector<double, kMaxSatsPerEpoch>& w_pr,
                            const StaticVector<double, kMaxSatsPerEpoch>& w_dop, double dt,
                            const IntegrityThresholds& thresholds, TrackingUpdate& out) const {
  const int n = static_cast<int>(ms.size());
  double stat = 0.0;
  for (int i = 0; i < n; ++i) {
    if (!usable[i]) continue;
    const double r = pr_residual(ms[i], models[i], x_, nullptr);
    const double u = r / models[i].sigma_m;
    const bool acc = tukey_weight(u, options_.tukey_c) > kAcceptedWeight;
    out.accepted[i] = acc;
    if (acc) {
      ++out.pseudoranges_accepted;
      stat += u * u;
    }
    if (w_dop[i] > kAcceptedWeight) ++out.dopplers_accepted;
  }
  out.test_statistic = stat;
  out.ok = true;
  if (out.pseudoranges_accepted >= 4) {
    out.test_threshold = thresholds.detection_threshold(out.pseudoranges_accepted);
    out.consistent = stat <= out.test_threshold;
  }
  const Geodetic geo = ecef_to_geodetic(x_.segment<3>(kPos));
  const Eigen::Matrix3d r = ecef_to_enu_rotation(geo.lat_rad, geo.lon_rad);
  const Eigen::Matrix3d c = r * p_.block<3, 3>(kPos, kPos) * r.transpose();
  // |u| at which the Tukey weight falls to kAcceptedWeight: the largest accepted normalised bias.
  const double u_accept = options_.tukey_c * std::sqrt(1.0 - std::sqrt(kAcceptedWeight));
  BiasEffects effects;
  for (int i = 0; i < n; ++i) {
    if (!out.accepted[i]) continue;
    Eigen::Vector3d e;
    pr_residual(ms[i], models[i], x_, &e);
    Eigen::Matrix<double, kStates, 1> h = Eigen::Matrix<double, kStates, 1>::Zero();
    h.segment<3>(kPos) = -e;
    h(kClk + clock_group(ms[i].sat.system)) = 1.0;
    const double sigma = models[i].sigma_m;
    const Eigen::Matrix<double, kStates, 1> gain = p_ * h * (w_pr[i] / (sigma * sigma));
    effects.push_back(r * gain.segment<3>(kPos) * (u_accept * sigma));
  }
  const ProtectionLevels pl = filter_protection_levels(
      c, correlation_inflation(dt, options_.error_correlation_time_s), effects, thresholds);
  out.hpl_m = pl.hpl_m;
  out.vpl_m = pl.vpl_m;
}

TrackingUpdate TrackingFilter::update(const GpsTime& t, const MeasurementSet& ms,
                                      const MeasurementResults& models, const WlsOptions& wls,
                                      const IntegrityThresholds& thresholds) {
  TrackingUpdate out;
  const int n = static_cast<int>(ms.size());
  out.accepted.resize(ms.size());
  for (auto& a : out.accepted) a = false;
  const double dt = t - t_;
  if (!initialized_ || !(dt > 0.0) || dt > options_.max_gap_s) return out;
  predict(dt);
  t_ = t;
  // Usable measurements: above the mask in the reference solution.
  StaticVector<bool, kMaxSatsPerEpoch> usable;
  usable.resize(ms.size());
  for (int i = 0; i < n; ++i) usable[i] = !models[i].below_mask && models[i].sigma_m > 0.0;
  align_clocks(ms, models, usable);
  StaticVector<double, kMaxSatsPerEpoch> w_pr, w_dop;
  w_pr.resize(ms.size());
  w_dop.resize(ms.size());
  if (!iterate(ms, models, wls, usable, w_pr, w_dop)) {
    initialized_ = false;
    return out;
  }
  assess(ms, models, usable, w_pr, w_dop, dt, thresholds, out);
  return out;
}

void TrackingFilter::constrain(const RoadConstraint& road) {
  if (!initialized_) return;
  // A scalar Kalman update: z = n . (point - x), H = [n^T 0 ...].
  const Eigen::Vector3d& n = road.normal_ecef;
  const double z = n.dot(road.point_m - x_.head<3>());
  const Eigen::Matrix<double, kStates, 1> ph = p_.leftCols<3>() * n;
  const double s = n.dot(ph.head<3>()) + road.sigma_m * road.sigma_m;
  if (!(s > 0.0) || !std::isfinite(z)) return;
  const Eigen::Matrix<double, kStates, 1> k = ph / s;
  x_ += k * z;
  p_ -= k * ph.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
}

}  // namespace urbantoll::gnss
