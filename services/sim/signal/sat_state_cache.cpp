#include "sim/signal/sat_state_cache.hpp"

#include <cmath>
#include <optional>

#include "gnss/core/constants.hpp"
#include "gnss/solver/measurement_builder.hpp"

namespace urbantoll::sim {
namespace {

/// Rotation of the ECEF frame of emission into that of reception, angle a = w tau.
Eigen::Vector3d rotate_z(const Eigen::Vector3d& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return Eigen::Vector3d(c * v.x() + s * v.y(), -s * v.x() + c * v.y(), v.z());
}

}  // namespace

SatStateCache::SatStateCache(const gnss::NavStore& nav, std::uint32_t system_mask,
                             const gnss::Geodetic& origin, double min_origin_elevation_rad)
    : nav_(&nav),
      origin_(origin),
      origin_ecef_(gnss::geodetic_to_ecef(origin)),
      min_elevation_rad_(min_origin_elevation_rad) {
  for (const gnss::SatId s : nav.satellites()) {
    if (s.system == gnss::GnssSystem::Sbas) continue;  // no orbit model
    if (system_mask & (1u << static_cast<int>(s.system))) candidates_.push_back(s);
  }
  sats_.reserve(candidates_.size());
}

void SatStateCache::update(const gnss::GpsTime& t) {
  time_ = t;
  sats_.clear();
  constexpr double w = gnss::kWgs84OmegaE_radps;
  constexpr double c = gnss::kSpeedOfLight_mps;
  for (const gnss::SatId sat : candidates_) {
    // Two broadcast evaluations: at t - 75 ms, then at the emission time for the origin that the
    // first one gives (to first order). The second is the reference; vehicles refine from it.
    const auto good = [](const std::optional<gnss::SatState>& s) {
      return s && s->position_m.allFinite() && s->velocity_mps.allFinite() && std::isfinite(s->clock_bias_s);
    };
    constexpr double tau0 = 0.075;
    const std::optional<gnss::SatState> first = nav_->state(sat, t - tau0);
    if (!good(first)) continue;
    double tau = tau0;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d x = first->position_m + first->velocity_mps * (tau0 - tau);
      tau = (rotate_z(x, w * tau) - origin_ecef_).norm() / c;
    }
    const std::optional<gnss::SatState> st = nav_->state(sat, t - tau);
    if (!good(st)) continue;
    CachedSat cs;
    cs.sat = sat;
    if (sat.system == gnss::GnssSystem::Glonass) {
      const int k = nav_->glonass_frequency(sat.prn);
      cs.glonass_channel = k == gnss::NavStore::kGlonassFrequencyUnknown ? 0 : k;
    }
    cs.carrier_freq_hz = gnss::primary_frequency_hz(sat, cs.glonass_channel);
    cs.ref_tau_s = tau;
    cs.position_m = st->position_m;
    cs.velocity_mps = st->velocity_mps;
    cs.clock_bias_s = st->clock_bias_s;
    cs.clock_drift_sps = st->clock_drift_sps;
    cs.group_delay_s = st->group_delay_s;
    const gnss::AzEl ae = gnss::azimuth_elevation(origin_ecef_, origin_, rotate_z(st->position_m, w * tau));
    cs.elevation_at_origin_rad = ae.elevation_rad;
    cs.azimuth_at_origin_rad = ae.azimuth_rad;
    if (ae.elevation_rad < min_elevation_rad_) continue;
    sats_.push_back(cs);
  }
}

EmissionGeometry SatStateCache::emission(const CachedSat& s, const Eigen::Vector3d& rx_m,
                                         const Eigen::Vector3d& rx_velocity_mps, double dt_rx_s) const {
  constexpr double w = gnss::kWgs84OmegaE_radps;
  constexpr double c = gnss::kSpeedOfLight_mps;
  // The reference state is at t_ref = time() - ref_tau. Reception at time() + dt_rx, emission at
  // time() + dt_rx - tau: offset from the reference dt = dt_rx - tau + ref_tau.
  double tau = s.ref_tau_s;
  Eigen::Vector3d x = s.position_m;
  double a = 0;
  for (int i = 0; i < 3; ++i) {
    const double dt = dt_rx_s - tau + s.ref_tau_s;
    x = s.position_m + s.velocity_mps * dt;
    a = w * tau;
    tau = (rotate_z(x, a) - rx_m).norm() / c;
  }
  const double dt = dt_rx_s - tau + s.ref_tau_s;
  x = s.position_m + s.velocity_mps * dt;
  a = w * tau;
  const Eigen::Vector3d p = rotate_z(x, a);
  const Eigen::Vector3d diff = p - rx_m;
  EmissionGeometry g;
  g.range_m = diff.norm();
  g.to_sat_ecef = diff / g.range_m;
  // d p / d t_rx = R v (1 - tau_dot) + w tau_dot R' x, R' x = (y', -x', 0) of the rotated vector;
  // tau_dot = range_rate / c, two passes.
  const Eigen::Vector3d rv = rotate_z(s.velocity_mps, a);
  const Eigen::Vector3d rprime(p.y(), -p.x(), 0.0);
  double rate = g.to_sat_ecef.dot(rv - rx_velocity_mps);
  for (int i = 0; i < 2; ++i) {
    const double tau_dot = rate / c;
    const Eigen::Vector3d pdot = rv * (1.0 - tau_dot) + w * tau_dot * rprime;
    rate = g.to_sat_ecef.dot(pdot - rx_velocity_mps);
  }
  g.range_rate_mps = rate;
  g.clock_bias_s = s.clock_bias_s + s.clock_drift_sps * dt;
  g.clock_drift_sps = s.clock_drift_sps;
  g.group_delay_s = s.group_delay_s;
  g.emission_time = time_ + (dt_rx_s - tau);
  return g;
}

}  // namespace urbantoll::sim
