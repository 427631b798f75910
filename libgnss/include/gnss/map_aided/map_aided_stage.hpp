// Map-aided positioning as a stage of the pipeline (Fouque & Bonnifait): the road cache around the
// prior, each candidate's own trench and constrained solution, then the segment chosen over time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "gnss/map_aided/road_candidates.hpp"
#include "gnss/map_aided/road_constraint.hpp"
#include "gnss/map_aided/road_height.hpp"
#include "gnss/map_aided/road_match.hpp"
#include "gnss/map_aided/road_selection.hpp"
#include "gnss/map_aided/segment_decoder.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls_options.hpp"
#include "gnss/urban_trench/trench_stage.hpp"

namespace urbantoll::gnss {

enum class RoadSelectionRule : std::uint8_t {
  Residual,  // the paper's §4: smallest residual among the valid candidates, connected ones first
  Decoder,   // the segment sequence decoded online (segment_decoder.hpp)
};
const char* to_string(RoadSelectionRule r);
RoadSelectionRule road_selection_from_string(const std::string& s);  // residual|decoder

struct MapAidedOptions {
  RoadMethod method = RoadMethod::UnknownElimination;
  RoadSelectionRule selection = RoadSelectionRule::Decoder;
  /// The road cache: segments within this of the prior. A prior from the filter is good to a few
  /// metres, one from an urban single-epoch fix to tens: 40 m keeps the true road in the cache.
  double candidate_radius_m = 40.0;
  /// The same when the previous epoch matched no road: the prior is then an unaided fix, tens of
  /// metres off in a canyon (the first fixes of a drive there are off by 100 m and more).
  double search_radius_m = 100.0;
  int max_candidates = 10;  // at most kMaxRoadCandidates
  RoadValidityOptions validity;
  SegmentDecoderOptions decoder;
  /// Antenna above the road surface (a car roof): the first guess of the height offset.
  double antenna_height_m = 1.5;
  /// Once this many redundant matched fixes have taught the vehicle's height above the nominal
  /// road surface (OSM has no heights), candidates must lie within learned_height_tolerance_m of
  /// it: 15 m, as an urban single-epoch fix's vertical error reaches 10 m and more (a bridge or
  /// an overpass is 5-10 m above or below: the test is coarse, the residuals do the rest).
  int height_learned_after = 20;
  double learned_height_tolerance_m = 15.0;
  /// Two-way roads: the vehicle keeps to its own half, centred this fraction of the half width
  /// right (drive_on_right) or left of the centre line in its direction of travel. One-way
  /// roads and unknown headings: the centre line.
  double lane_offset_fraction = 0.5;
  bool drive_on_right = true;
  /// "Connected to the previous segment" (§4.3): reachable from the previous fix within this.
  double connect_reach_m = 30.0;
  /// Classify and correct the satellites in each candidate's own street section (when sections
  /// are known) rather than in the section at the prior.
  bool trench_per_candidate = true;
  /// A fix the estimator positioned itself (4 satellites and more) is constrained to the chosen
  /// road only when the choice leads the runner-up by this margin (log-likelihood, or residual
  /// norm for the residual rule): at a junction two segments fit alike, and pulling the fix onto
  /// the wrong one's lane costs more than the road gains. Below it the fix keeps its position
  /// and gets the segment as a label. 0 = always constrain.
  double constrain_min_margin = 2.0;
  /// With too few satellites for a fix (3 along one street), the road-constrained solution has no
  /// redundancy and an ill-determined along-road coordinate and height (tens of metres off in
  /// the simulated London runs): a tracking filter's prediction, good to about 1.5 m across and
  /// 4 m in height after a second, enters each candidate's solution as a soft observation.
  double predicted_prior_sigma_h_m = 1.5, predicted_prior_sigma_v_m = 4.0;
  std::string validate() const;  // empty when usable
};

class MapAidedStage {
 public:
  MapAidedStage(MapAidedOptions options, TrenchOptions trench);  // throws std::invalid_argument

  /// One epoch: candidates around `prior_m`, solved and selected. `sections` (may be null) gives
  /// street sections when the roads do not; `trench` is the pipeline's stage (its LOS law is
  /// learned once, from the chosen candidate). `prior_predicted`: the prior is a tracking filter's
  /// prediction and this epoch has too few satellites for a fix of its own; each candidate's
  /// solution then takes the prediction as a soft observation. Allocation-free.
  RoadMatch apply(const MeasurementSet& ms, const Eigen::Vector3d& prior_m, const Eigen::Vector2d* heading_en,
                  double time_s, const RoadCandidates& roads, const StreetSectionSource* sections,
                  TrenchStage& trench, const WlsOptions& wls, double gps_tow_s, double day_of_year,
                  bool prior_predicted = false);

  /// After a Matched apply: the chosen candidate, the set its trench left (or the input set) and
  /// whether its trench applied.
  const CandidateSolution& chosen() const { return candidates_[chosen_]; }
  const MeasurementSet& chosen_set() const { return chosen_set_; }
  const TrenchSummary& chosen_trench() const { return chosen_trench_; }
  RoadConstraint constraint() const;
  /// The epoch's observations at the prior (every candidate's before its trench).
  const RoadObservations& observations() const { return base_; }
  /// The fix's place on the chosen segment (along, lateral), from its final ECEF position.
  RoadProjection locate(const Eigen::Vector3d& fix_m) const;
  /// Learns the vehicle's height above the nominal road from a final fix on the chosen segment
  /// (only `well_determined` ones: checked, with redundancy to spare).
  void learn_height(const Eigen::Vector3d& fix_m, bool well_determined);
  const CandidateSolutions& candidates() const { return candidates_; }
  /// An epoch the stage did not run (no prior): the decoder's sequence breaks there.
  void skip(double time_s) { decoder_.skip(time_s); }
  /// After apply or skip: the decoder's revised decision for the epoch options.decoder.lag_epochs
  /// back (invalid with lag 0, the residual rule, or no hypothesis then).
  RoadRevision revision() const;
  const MapAidedOptions& options() const { return options_; }

 private:
  double lateral_offset_m(const RoadPlane& plane, const Eigen::Vector2d* heading_en) const;
  SectionMatch section_for(const RoadPlane& plane, double along_m, const RoadCandidates& roads,
                           const StreetSectionSource* sections) const;
  void solve_candidate(const MeasurementSet& ms, const Eigen::Vector2d* heading_en,
                       const RoadCandidates& roads, const StreetSectionSource* sections, TrenchStage& trench,
                       const WlsOptions& wls, double gps_tow_s, double day_of_year, CandidateSolution& c);
  void mark_connected(const RoadCandidates& roads);
  void keep_chosen(const MeasurementSet& ms, const Eigen::Vector2d* heading_en, const RoadCandidates& roads,
                   const StreetSectionSource* sections, TrenchStage& trench, const WlsOptions& wls,
                   double gps_tow_s, double day_of_year);

  MapAidedOptions options_;
  SegmentDecoder decoder_;
  std::array<RoadCandidate, kMaxRoadCandidates> found_{};
  CandidateSolutions candidates_;
  LocalTangentFrame frame_;
  Eigen::Vector3d prior_enu_{0, 0, 0};
  RoadPrior prior_;
  RoadObservations base_, trial_;
  MeasurementSet trench_set_, chosen_set_;
  TrenchSummary chosen_trench_;
  int chosen_ = -1;
  // The previous epoch's choice (the paper's connectivity preference).
  bool have_previous_ = false;
  RoadPosition previous_;
  // The vehicle's height above the nominal road surface, learned.
  RoadHeightLearner height_;
};

}  // namespace urbantoll::gnss
