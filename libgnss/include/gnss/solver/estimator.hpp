// The estimator interface of the positioning pipeline: one epoch's measurements and model in, the
// fix filled in. Spp/Raim (WLS + FDE), Robust (consensus) and Track are units behind it.
#pragma once

#include <Eigen/Core>

#include "gnss/map_aided/road_constraint.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::gnss {

/// What an estimator is given for one epoch (references: valid for the call only).
struct EpochInput {
  const MeasurementSet& measurements;
  GpsTime time;
  double day_of_year = 180.0;
  const WlsOptions& wls;   // this epoch's model: adapted C/N0 reference, the snapshot's Klobuchar
  Eigen::Vector3d seed_m;  // where the iteration starts (the previous position; zero = Earth's centre)
  /// When set, a single-epoch estimator copies the per-measurement models of its all-satellite
  /// solution here (atmosphere, sigma, mask: what the tracking filter updates with).
  MeasurementResults* reference_models = nullptr;
};

/// What an estimate leaves besides the fix: the single-epoch solution behind it.
struct Estimate {
  PositionSolution single_epoch;  // for Track: the solution that starts and watches the filter
  bool seeds_next_epoch = false;  // it gave a position: the next epoch starts from it
};

class Estimator {
 public:
  virtual ~Estimator() = default;
  Estimator() = default;
  Estimator(const Estimator&) = delete;
  Estimator& operator=(const Estimator&) = delete;

  /// Positions one epoch into `fix` (default-constructed by the caller: the fix is built in place,
  /// the hot path copies no per-satellite table).
  virtual Estimate estimate(const EpochInput& in, Fix& fix) = 0;
  /// After estimate(), on the same input: the road the map-aided stage chose, as an observation.
  /// `models`: the input's measurements modelled at the prior (for an update on fewer satellites
  /// than a single-epoch solution needs). Returns true when `fix` now holds the estimator's
  /// road-aided position; false (the default: single-epoch estimators have no memory to put it
  /// in) lets the pipeline adopt the road-constrained solution instead.
  virtual bool apply_road(const EpochInput& in, const RoadConstraint& road, const MeasurementResults& models,
                          Fix& fix) {
    (void)in;
    (void)road;
    (void)models;
    (void)fix;
    return false;
  }
};

}  // namespace urbantoll::gnss
