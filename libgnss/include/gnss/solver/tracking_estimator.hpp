// Track: the Doppler-aided tracking filter, started and watched by a single-epoch estimator
// handed to it (Robust by default); restarted when it drifts away from trusted single-epoch fixes.
#pragma once

#include <memory>
#include <string>

#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/estimator.hpp"
#include "gnss/solver/tracking_filter.hpp"

namespace urbantoll::gnss {

struct TrackingEstimatorOptions {
  TrackingFilterOptions filter;
  double divergence_m = 50.0;  // filter vs. a valid single-epoch fix: restart when farther ...
  int divergence_epochs = 5;   // ... for this many epochs in a row
  // Added to the single-epoch position variance at a start: the NLOS it may have kept (5 m).
  double start_extra_sigma_m = 5.0;
  std::string validate() const;
};

class TrackingEstimator final : public Estimator {
 public:
  /// Throws std::invalid_argument with options.validate()'s message, or without `single_epoch`.
  TrackingEstimator(TrackingEstimatorOptions options, std::unique_ptr<Estimator> single_epoch,
                    std::shared_ptr<const IntegrityThresholds> thresholds);
  Estimate estimate(const EpochInput& in, Fix& fix) override;
  bool apply_road(const EpochInput& in, const RoadConstraint& road, const MeasurementResults& models,
                  Fix& fix) override;

 private:
  void start(const PositionSolution& single, const GpsTime& t, bool trusted);
  bool diverged(const PositionSolution& single, const Fix& single_fix, bool trusted);
  void apply_filter(const MeasurementSet& ms, const TrackingUpdate& u, Fix& fix) const;
  void road_aided(const EpochInput& in, const RoadConstraint& road, Fix& fix);
  void take_position(Fix& fix) const;

  TrackingEstimatorOptions options_;
  std::unique_ptr<Estimator> single_epoch_;
  std::shared_ptr<const IntegrityThresholds> thresholds_;
  TrackingFilter filter_;
  MeasurementResults models_;  // this epoch's all-satellite models, from the single-epoch estimator
  int divergent_epochs_ = 0;
  bool updated_ = false;  // the filter took this epoch's measurements
};

}  // namespace urbantoll::gnss
