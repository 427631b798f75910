// Doppler-aided robust tracking filter: position, velocity, one clock per constellation and a
// common clock drift, updated from pseudoranges and Dopplers with iteratively reweighted gating.
// The pseudorange/range-rate model is measurement_model.hpp's; protection levels filter_protection.hpp's.
#pragma once

#include <Eigen/Core>
#include <string>

#include "gnss/integrity/thresholds.hpp"
#include "gnss/map_aided/road_constraint.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::gnss {

struct TrackingFilterOptions {
  double accel_sigma_horizontal_mps2 = 2.0;  // white-acceleration process noise of a road vehicle
  double accel_sigma_vertical_mps2 = 0.5;
  double clock_sigma_m_per_sqrt_s = 2.0;    // receiver clock bias random walk
  double drift_sigma_mps_per_sqrt_s = 0.5;  // receiver clock drift random walk
  double doppler_sigma_mps = 0.2;           // range-rate sigma at the C/N0 reference ...
  double doppler_cn0_decade_db = 20.0;      // ... tenfold for every this many dB below it
  double huber_k = 1.5;                     // first iterations: Huber weights
  double tukey_c = 4.0;                     // last iterations: Tukey biweight (rejects NLOS)
  int iterations = 6;
  double max_gap_s = 10.0;      // longer gaps restart the filter
  double clock_jump_m = 100.0;  // common pseudorange innovation taken as a clock jump
  /// Urban pseudorange errors are correlated in time (multipath, NLOS persist), which the filter's
  /// white-noise covariance ignores; protection levels inflate it by (1 + rho) / (1 - rho), the
  /// variance factor of an AR(1) error with rho = exp(-dt / correlation time).
  double error_correlation_time_s = 1.0;

  /// Empty when the options are usable; otherwise a readable message naming the bad option.
  std::string validate() const;
};

/// Outcome of one filter step.
struct TrackingUpdate {
  bool ok = false;          // an estimate exists after this step
  bool consistent = false;  // innovation test passed with at least 4 accepted pseudoranges
  int pseudoranges_accepted = 0;
  int dopplers_accepted = 0;
  StaticVector<bool, kMaxSatsPerEpoch> accepted;  // per measurement (pseudorange weight > 0.5)
  double test_statistic = 0.0;
  double test_threshold = 0.0;
  double hpl_m = 0.0, vpl_m = 0.0;
};

class TrackingFilter {
 public:
  static constexpr int kStates = 3 + 3 + kSystemCount + 1;
  using State = Eigen::Matrix<double, kStates, 1>;
  using Covariance = Eigen::Matrix<double, kStates, kStates>;

  explicit TrackingFilter(TrackingFilterOptions options = {});

  bool initialized() const { return initialized_; }
  void reset() { initialized_ = false; }
  /// Starts from a single-epoch solution (position and clocks), velocity unknown.
  void initialize(const GpsTime& t, const PositionSolution& fix, const Eigen::Matrix3d& position_cov_ecef);

  /// Predicts to time t and updates with the measurements; `models` gives the atmosphere, mask
  /// and sigmas per measurement (from a WLS solution on the same set, aligned with `ms`).
  TrackingUpdate update(const GpsTime& t, const MeasurementSet& ms, const MeasurementResults& models,
                        const WlsOptions& wls, const IntegrityThresholds& thresholds);

  /// Updates the estimate with the road as an observation (after update()): the position's
  /// component along the plane's normal is pulled to the plane, to the constraint's sigma.
  void constrain(const RoadConstraint& road);

  Eigen::Vector3d position_m() const { return x_.head<3>(); }
  Eigen::Vector3d velocity_mps() const { return x_.segment<3>(3); }
  double clock_m(int system) const { return x_(6 + system); }
  Eigen::Matrix3d position_cov_ecef() const { return p_.topLeftCorner<3, 3>(); }
  const GpsTime& time() const { return t_; }

 private:
  void predict(double dt);
  void add_process_noise(double dt);
  void align_clocks(const MeasurementSet& ms, const MeasurementResults& models,
                    const StaticVector<bool, kMaxSatsPerEpoch>& usable);
  bool iterate(const MeasurementSet& ms, const MeasurementResults& models, const WlsOptions& wls,
               const StaticVector<bool, kMaxSatsPerEpoch>& usable,
               StaticVector<double, kMaxSatsPerEpoch>& w_pr, StaticVector<double, kMaxSatsPerEpoch>& w_dop);
  void assess(const MeasurementSet& ms, const MeasurementResults& models,
              const StaticVector<bool, kMaxSatsPerEpoch>& usable,
              const StaticVector<double, kMaxSatsPerEpoch>& w_pr,
              const StaticVector<double, kMaxSatsPerEpoch>& w_dop, double dt,
              const IntegrityThresholds& thresholds, TrackingUpdate& out) const;
  double pr_residual(const Measurement& m, const MeasurementResult& model, const State& x,
                     Eigen::Vector3d* e_out) const;

  TrackingFilterOptions options_;
  bool initialized_ = false;
  GpsTime t_;
  State x_ = State::Zero();
  Covariance p_ = Covariance::Identity();
  std::uint32_t clock_known_ = 0;  // systems whose clock state has been initialised
};

}  // namespace urbantoll::gnss
