// One code measurement ready for the position solver: satellite position at emission (in the
// ECEF frame of emission time) and the pseudorange already corrected for satellite clock/group delay.
#pragma once

#include <Eigen/Core>

#include "gnss/core/constants.hpp"
#include "gnss/core/sat_id.hpp"
#include "gnss/core/static_vector.hpp"
#include "gnss/obs/observation.hpp"

namespace urbantoll::gnss {

struct Measurement {
  SatId sat;
  Eigen::Vector3d sat_position_m{0, 0, 0};  // ECEF of emission time (or reception time, see below)
  double range_m = 0.0;                     // pseudorange + c*dt_sat - c*group_delay
  double carrier_freq_hz = 0;               // for scaling the L1 ionosphere
  double cn0_dbhz = 0.0;                    // 0 = unknown
  double doppler_hz = 0.0;                  // 0 = unknown
  Eigen::Vector3d sat_velocity_mps{0, 0, 0};
  double sat_clock_drift_sps = 0.0;
  double sat_accuracy_m = 0.0;     // broadcast URA/SISA
  double prior_variance_m2 = 0.0;  // data-set-supplied variance (0 = none)
  /// > 0: replaces the weighting model's sigma (an upstream stage knows this range's error better:
  /// the Urban Trench's corrected NLOS ranges); the prior and model variances still add.
  double sigma_override_m = 0.0;
  bool atmosphere_corrected = false;    // true: do not apply ionosphere/troposphere models
  bool sat_in_reception_frame = false;  // true: position already rotated into the reception frame
};

using MeasurementSet = StaticVector<Measurement, kMaxSatsPerEpoch>;

/// Receiver clock unknown a constellation's ranges share. QZSS time is aligned with GPST and its
/// L1 C/A is interoperable: it shares the GPS clock; every other system has its own.
constexpr int clock_group(GnssSystem s) {
  return s == GnssSystem::Qzss ? static_cast<int>(GnssSystem::Gps) : static_cast<int>(s);
}

/// Earth-rotation (Sagnac) correction: the ECEF frame of emission time is rotated about z by
/// omega_e * tau into the frame of reception time, tau = the geometric flight time to rx.
struct ReceptionFrameRotation {
  double cos_a = 1.0, sin_a = 0.0;
  ReceptionFrameRotation(const Eigen::Vector3d& sat_emission_m, const Eigen::Vector3d& rx_m) {
    const double a = kWgs84OmegaE_radps * (sat_emission_m - rx_m).norm() / kSpeedOfLight_mps;
    // a < 1e-5 rad: the Taylor series to third order is exact to 1e-27.
    const double a2 = a * a;
    cos_a = 1.0 - 0.5 * a2;
    sin_a = a * (1.0 - a2 / 6.0);
  }
  Eigen::Vector3d operator()(const Eigen::Vector3d& v) const {
    return Eigen::Vector3d(cos_a * v.x() + sin_a * v.y(), -sin_a * v.x() + cos_a * v.y(), v.z());
  }
};

}  // namespace urbantoll::gnss
