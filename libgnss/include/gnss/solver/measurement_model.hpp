// The pseudorange and range-rate model every estimator shares: satellite in the reception frame,
// line of sight, azimuth/elevation, broadcast ionosphere, troposphere and the a-priori variance.
#pragma once

#include <Eigen/Core>

#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls_options.hpp"

namespace urbantoll::gnss {

/// Terms of one pseudorange that depend on the receiver position only slowly (refreshed while
/// the position still moves): direction, atmosphere delays, mapping factors, variance.
struct PseudorangeTerms {
  double azimuth_rad = 0.0, elevation_rad = kPi / 2;
  double iono_m = 0.0, tropo_m = 0.0, variance_m2 = 1.0;
  double map_hydro = 0.0, map_wet = 0.0;  // troposphere mapping factors at this elevation
};

/// Where the atmosphere is evaluated: receiver position and the epoch's time of week.
struct AtmosphereSite {
  Geodetic receiver;
  TropoContext tropo;  // zenith delays at the receiver (invalid: no troposphere)
  double gps_tow_s = 0.0;
  double bdt_tow_s = 0.0;
};
/// BeiDou time of week of a GPS time of week (BDT = GPST - 14 s, wrapped into the week).
double bdt_tow_s(double gps_tow_s);

struct SatelliteAtReception {
  Eigen::Vector3d position_m;
  Eigen::Vector3d velocity_mps;
};
/// Satellite position rotated from the emission-time frame into the reception-time frame (Sagnac).
Eigen::Vector3d satellite_position_at_reception(const Measurement& m, const Eigen::Vector3d& rx_m);
SatelliteAtReception satellite_at_reception(const Measurement& m, const Eigen::Vector3d& rx_m);

/// Azimuth in [0, 2 pi) and elevation of a receiver-to-satellite unit vector `los_unit_ecef`.
AzEl azimuth_elevation(const Eigen::Matrix3d& ecef_to_enu, const Eigen::Vector3d& los_unit_ecef);

/// Ionosphere and troposphere delays (and mapping factors) at `t.azimuth_rad/elevation_rad`.
void model_atmosphere(const Measurement& m, const WlsOptions& o, const AtmosphereSite& site,
                      PseudorangeTerms& t);
/// Troposphere delay from the mapping factors in `t` and the zenith delays of `tropo`.
inline double tropo_delay_m(const TropoContext& tropo, const PseudorangeTerms& t) {
  return tropo.zenith.hydrostatic_m * t.map_hydro + tropo.zenith.wet_m * t.map_wet;
}
/// A-priori variance of the pseudorange under the configured weighting law.
double pseudorange_variance_m2(const Measurement& m, const WlsOptions& o, double elevation_rad,
                               double iono_m);

/// Observed minus modelled pseudorange for geometric range `rho_m` and receiver clock `clock_m`.
inline double pseudorange_residual_m(const Measurement& m, double rho_m, double clock_m, double iono_m,
                                     double tropo_m) {
  return m.range_m - (rho_m + clock_m + iono_m + tropo_m);
}

/// Range rate [m/s] observed by the Doppler measurement (sign: approaching = negative).
inline double observed_range_rate_mps(const Measurement& m) {
  return -m.doppler_hz * kSpeedOfLight_mps / m.carrier_freq_hz;
}
/// Geometric range rate of the satellite `s` seen from a receiver at `rx_m` moving at `v_mps`,
/// `los_unit` the unit line of sight, with the Earth-rotation term.
double geometric_range_rate_mps(const SatelliteAtReception& s, const Eigen::Vector3d& los_unit,
                                const Eigen::Vector3d& rx_m, const Eigen::Vector3d& v_mps);

}  // namespace urbantoll::gnss
