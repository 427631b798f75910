// Satellite states of one epoch time, shared by all vehicles (broadcast orbit/clock at the origin's
// emission time), and the exact emission geometry (flight time, Earth rotation) for any receiver.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "gnss/core/sat_id.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::sim {

/// One satellite's broadcast state at the reference emission time of the epoch.
struct CachedSat {
  gnss::SatId sat;
  int glonass_channel = 0;
  double carrier_freq_hz = 0.0;
  double ref_tau_s = 0.0;               // flight time from the satellite to the origin
  Eigen::Vector3d position_m{0, 0, 0};  // ECEF of the reference emission time (that instant's frame)
  Eigen::Vector3d velocity_mps{0, 0, 0};
  double clock_bias_s = 0.0;  // dt_sv incl. relativity (t_sys = t_sv - dt_sv)
  double clock_drift_sps = 0.0;
  double group_delay_s = 0.0;
  double elevation_at_origin_rad = 0.0;
  double azimuth_at_origin_rad = 0.0;
};

/// What one receiver receives from one satellite, in the ECEF frame of reception time.
struct EmissionGeometry {
  double range_m = 0.0;                  // |R(w tau) x_sat(t_tx) - x_rx(t_rx)|
  double range_rate_mps = 0.0;           // d range / d t_rx (receiver and satellite motion)
  Eigen::Vector3d to_sat_ecef{0, 0, 0};  // unit vector receiver -> satellite
  double clock_bias_s = 0.0;             // dt_sv at t_tx
  double clock_drift_sps = 0.0;
  double group_delay_s = 0.0;
  gnss::GpsTime emission_time;  // t_tx (GPST)
};

class SatStateCache {
 public:
  /// Satellites of the store whose system is in system_mask; origin = the scene's origin.
  SatStateCache(const gnss::NavStore& nav, std::uint32_t system_mask, const gnss::Geodetic& origin,
                double min_origin_elevation_rad = -5.0 * 3.14159265358979323846 / 180.0);

  /// Computes the states for receptions at GPST t (2 broadcast evaluations per satellite). Keeps
  /// the satellites with a healthy record and an elevation at the origin above the minimum.
  void update(const gnss::GpsTime& t);
  const std::vector<CachedSat>& sats() const { return sats_; }
  const gnss::GpsTime& time() const { return time_; }
  /// Satellites of the mask with at least one record in the store.
  const std::vector<gnss::SatId>& candidates() const { return candidates_; }

  /// Exact geometry for a receiver at rx_m (ECEF) moving at rx_velocity_mps, receiving at
  /// GPST time() + dt_rx_s (|dt_rx_s| a few ms at most): the emission time solves
  /// t_rx - t_tx = |R(w (t_rx - t_tx)) x(t_tx) - x_rx| / c, x(t) from the reference state to
  /// first order (error below a nanometre for |t_tx - t_ref| < 1 ms).
  EmissionGeometry emission(const CachedSat& s, const Eigen::Vector3d& rx_m,
                            const Eigen::Vector3d& rx_velocity_mps, double dt_rx_s) const;

 private:
  const gnss::NavStore* nav_;
  gnss::Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  double min_elevation_rad_;
  std::vector<gnss::SatId> candidates_;
  std::vector<CachedSat> sats_;
  gnss::GpsTime time_;
};

}  // namespace urbantoll::sim
