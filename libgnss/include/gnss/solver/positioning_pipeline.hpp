// The positioning pipeline of one receiver (vehicle): epoch in -> measurements -> estimator ->
// integrity -> fix out, with the navigation snapshot passed per call. The new API (docs/architecture.md).
#pragma once

#include <memory>
#include <string>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/integrity/thresholds.hpp"
#include "gnss/map_aided/map_aided_stage.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/solver/cn0_reference.hpp"
#include "gnss/solver/consensus_estimator.hpp"
#include "gnss/solver/epoch_order.hpp"
#include "gnss/solver/estimator.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/tracking_estimator.hpp"
#include "gnss/solver/wls_fde_estimator.hpp"
#include "gnss/urban_trench/street_section.hpp"
#include "gnss/urban_trench/trench_stage.hpp"

namespace urbantoll::gnss {

/// Options of every stage, one struct per unit (Ceres style); defaults are the recommended
/// configuration and `urbantoll solve`'s defaults.
struct PipelineOptions {
  SolveMode mode = SolveMode::Track;
  MeasurementBuilderOptions build;
  WlsOptions wls;
  Cn0ReferenceOptions cn0_reference;
  double p_false_alarm = 1e-3;  // per-epoch probability of a false alarm of the global test
  double p_missed_detection = 1e-3;
  WlsFdeOptions fde;  // Spp/Raim, and the check of Robust's consensus set (exclude is set by the mode)
  ConsensusOptions consensus;  // Robust, and Track's single-epoch estimator
  TrackingEstimatorOptions tracking;
  TrenchOptions trench;       // used when a call's context gives street sections
  MapAidedOptions map_aided;  // used when a call's context gives roads

  /// Empty when every option is usable; otherwise a readable message naming the bad option.
  std::string validate() const;
};

/// What a call may need besides the epoch; valid for the call only.
struct SolveContext {
  const NavStore* nav = nullptr;  // ephemeris snapshot; null for pre-positioned input (smartLoc)
  /// Urban Trench street sections (docs/urban-trench.md); null = no trench stage.
  const StreetSectionSource* sections = nullptr;
  /// Road segments for map-aided positioning (docs/map-matching.md); null = none.
  const RoadCandidates* roads = nullptr;
};

/// The estimator of `options.mode`, with its single-epoch estimator for Track.
std::unique_ptr<Estimator> make_estimator(const PipelineOptions& options,
                                          std::shared_ptr<const IntegrityThresholds> thresholds);

class PositioningPipeline {
 public:
  /// Throws std::invalid_argument with options.validate()'s message. `thresholds` may be shared
  /// by many pipelines (one per vehicle); built from the options if null or for other probabilities.
  explicit PositioningPipeline(PipelineOptions options,
                               std::shared_ptr<const IntegrityThresholds> thresholds = nullptr);

  /// The fix of one epoch: refused (Rejected) unless later than the previous one; measurements
  /// built on `context.nav`.
  Fix solve(const ObsEpoch& epoch, const SolveContext& context);
  /// Same, on measurements already built (by the caller, on its snapshot); no ordering check.
  Fix solve_measurements(const MeasurementSet& ms, const GpsTime& time, double day_of_year,
                         const SolveContext& context);

  const PipelineOptions& options() const { return options_; }
  const BuildCounters& build_counters() const { return counters_; }
  long duplicate_epochs() const { return order_.duplicates(); }
  long out_of_order_epochs() const { return order_.out_of_order(); }
  /// C/N0 reference [dB-Hz] the weighting currently uses.
  double cn0_reference_dbhz() const { return cn0_.reference_dbhz(); }

 private:
  Fix rejected(const ObsEpoch& epoch, EpochOrder::Verdict verdict) const;
  /// Where the trench looks the section up: the previous fix while fresh, else an all-satellite
  /// solution of this epoch; zero when there is neither.
  Eigen::Vector3d trench_prior(const MeasurementSet& ms, const GpsTime& time, double doy) const;
  void annotate_trench(const MeasurementSet& ms, const GpsTime& time, double doy, Fix& fix) const;
  void remember_fix(const Fix& fix);
  /// The epoch's prior and the direction of travel (for the trench and the road cache).
  bool heading(Eigen::Vector2d& out) const;
  /// Map-aided: the road cache around the epoch's fix solved and a segment chosen.
  RoadMatch match_road(const MeasurementSet& ms, const GpsTime& time, double doy, const SolveContext& context,
                       const Fix& fix);
  /// The chosen road into the estimator, or its constrained solution as the fix.
  void finish_road(const MeasurementSet& ms, const EpochInput& in, Fix& fix);

  PipelineOptions options_;
  std::shared_ptr<const IntegrityThresholds> thresholds_;
  std::unique_ptr<Estimator> estimator_;
  Cn0Reference cn0_;
  EpochOrder order_;
  BuildCounters counters_;
  WlsOptions epoch_wls_;  // this epoch's model: options_.wls + adapted C/N0 reference + Klobuchar
  Eigen::Vector3d seed_m_{0, 0, 0};
  TrenchStage trench_;
  MapAidedStage map_;
  MeasurementResults road_models_;  // the estimator's set modelled at the prior (map-aided)
  MeasurementSet trench_ms_;        // the set the trench leaves for the estimator
  // The previous fix, as the trench's prior and heading.
  bool have_last_fix_ = false;
  Eigen::Vector3d last_fix_m_{0, 0, 0};
  GpsTime last_fix_time_;
  Eigen::Vector2d velocity_en_mps_{0, 0};  // smoothed east/north velocity
  bool have_velocity_ = false;
  Eigen::Vector2d last_heading_en_{0, 1};  // the last direction of travel while moving (map-aided)
  bool have_heading_ = false;
};

}  // namespace urbantoll::gnss
