// PositionEngine: the former per-receiver engine API, kept as a thin facade over
// PositioningPipeline (positioning_pipeline.hpp, the new API) with a fixed NavStore.
#pragma once

#include <memory>
#include <string>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/integrity/raim.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "gnss/solver/tracking_filter.hpp"
#include "gnss/solver/wls.hpp"

namespace urbantoll::gnss {

/// Flat options of the facade; pipeline_options() maps them onto the per-unit PipelineOptions.
struct PositionEngineOptions {
  SolveMode mode = SolveMode::Track;
  WlsOptions wls;
  MeasurementBuilderOptions build;
  double p_false_alarm = 1e-3;  // per-epoch probability of a false alarm of the global test
  double p_missed_detection = 1e-3;
  int max_exclusions = WlsFdeOptions{}.max_exclusions;  // RAIM FDE: exclusions per epoch at most
  double max_gdop = WlsFdeOptions{}.max_gdop;           // no fix above this (RTKLIB's default)
  bool adaptive_cn0_reference = Cn0ReferenceOptions{}.adaptive;
  double cn0_reference_quantile = Cn0ReferenceOptions{}.quantile;
  // Robust mode
  int consensus_trials = ConsensusOptions{}.trials;
  double inlier_sigma = ConsensusOptions{}.inlier_sigma;
  // Track mode
  TrackingFilterOptions tracking;
  double divergence_m = TrackingEstimatorOptions{}.divergence_m;
  int divergence_epochs = TrackingEstimatorOptions{}.divergence_epochs;
};

PipelineOptions pipeline_options(const PositionEngineOptions& o);

class PositionEngine {
 public:
  /// `thresholds` may be shared by many engines (one per vehicle); built from the options if null.
  /// `nav` must outlive the engine (the pipeline takes the snapshot per call instead).
  PositionEngine(PositionEngineOptions options, const NavStore* nav,
                 std::shared_ptr<const IntegrityThresholds> thresholds = nullptr);

  /// Computes the fix of one epoch. The previous fix only seeds the iteration (results do not
  /// depend on it beyond numerical convergence).
  Fix solve(const ObsEpoch& epoch) { return pipeline_.solve(epoch, SolveContext{nav_}); }

  /// Same, on measurements already built (used by benchmarks and the smartLoc path).
  Fix solve_measurements(const MeasurementSet& ms, const GpsTime& time, double day_of_year) {
    return pipeline_.solve_measurements(ms, time, day_of_year, SolveContext{nav_});
  }

  /// The options given, with the Klobuchar coefficients of `nav` filled in where they were unset.
  const PositionEngineOptions& options() const { return options_; }
  const BuildCounters& build_counters() const { return pipeline_.build_counters(); }
  /// Epochs refused because their time equals (duplicate) or precedes (out of order) the last one.
  long duplicate_epochs() const { return pipeline_.duplicate_epochs(); }
  long out_of_order_epochs() const { return pipeline_.out_of_order_epochs(); }
  /// C/N0 reference [dB-Hz] the weighting currently uses.
  double cn0_reference_dbhz() const { return pipeline_.cn0_reference_dbhz(); }

 private:
  PositionEngineOptions options_;
  const NavStore* nav_;
  PositioningPipeline pipeline_;
};

}  // namespace urbantoll::gnss
