#include "gnss/map_aided/map_aided_stage.hpp"

#include <cmath>
#include <limits>
#include <span>
#include <stdexcept>

#include "gnss/map_aided/plane_fusion.hpp"
#include "gnss/map_aided/road_observations.hpp"
#include "gnss/map_aided/unknown_elimination.hpp"

namespace urbantoll::gnss {

const char* to_string(RoadSelectionRule r) {
  return r == RoadSelectionRule::Residual ? "residual" : "decoder";
}

RoadSelectionRule road_selection_from_string(const std::string& s) {
  if (s == "residual") return RoadSelectionRule::Residual;
  if (s == "decoder") return RoadSelectionRule::Decoder;
  throw std::invalid_argument("unknown road selection '" + s + "' (residual|decoder)");
}

const char* to_string(RoadState s) {
  switch (s) {
    case RoadState::Off:
      return "off";
    case RoadState::NoPrior:
      return "no-prior";
    case RoadState::NoCandidate:
      return "no-candidate";
    case RoadState::NoValid:
      return "no-valid";
    case RoadState::Matched:
      return "matched";
  }
  return "?";
}

std::string MapAidedOptions::validate() const {
  if (!(candidate_radius_m > 0.0) || !(search_radius_m >= candidate_radius_m))
    return "map-aided candidate_radius_m must be > 0 and search_radius_m >= it";
  if (max_candidates < 1 || max_candidates > kMaxRoadCandidates)
    return "map-aided max_candidates must be 1.." + std::to_string(kMaxRoadCandidates);
  if (const std::string e = validity.validate(); !e.empty()) return e;
  if (const std::string e = decoder.validate(); !e.empty()) return e;
  if (!std::isfinite(antenna_height_m)) return "map-aided antenna_height_m must be finite";
  if (height_learned_after < 1 || !(learned_height_tolerance_m > 0.0))
    return "map-aided height_learned_after must be >= 1 and learned_height_tolerance_m > 0";
  if (!(lane_offset_fraction >= 0.0 && lane_offset_fraction <= 1.0))
    return "map-aided lane_offset_fraction must be in [0, 1]";
  if (!(connect_reach_m >= 0.0)) return "map-aided connect_reach_m must be >= 0";
  if (!(constrain_min_margin >= 0.0)) return "map-aided constrain_min_margin must be >= 0";
  if (!(predicted_prior_sigma_h_m > 0.0) || !(predicted_prior_sigma_v_m > 0.0))
    return "map-aided predicted_prior_sigma_h_m and predicted_prior_sigma_v_m must be > 0";
  return {};
}

MapAidedStage::MapAidedStage(MapAidedOptions options, TrenchOptions trench)
    : options_(options),
      decoder_(options.decoder),
      height_(options.antenna_height_m, options.height_learned_after) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (const std::string e = trench.validate(); !e.empty()) throw std::invalid_argument(e);
}

double MapAidedStage::lateral_offset_m(const RoadPlane& plane, const Eigen::Vector2d* heading_en) const {
  if (plane.candidate.oneway || !heading_en) return 0.0;
  const bool forward = heading_en->x() * plane.along.x() + heading_en->y() * plane.along.y() >= 0.0;
  const double side = options_.drive_on_right ? 1.0 : -1.0;  // + = right of the direction of travel
  return (forward ? side : -side) * options_.lane_offset_fraction * plane.candidate.half_width_m;
}

SectionMatch MapAidedStage::section_for(const RoadPlane& plane, double along_m, const RoadCandidates& roads,
                                        const StreetSectionSource* sections) const {
  SectionMatch m;
  m.section = roads.section_on(plane.candidate.key, along_m);
  if (m.section || !sections) return m;
  return sections->section_at(frame_.ecef(plane.point(along_m, 0.0, plane.surface_up_m(along_m))));
}

void MapAidedStage::solve_candidate(const MeasurementSet& ms, const Eigen::Vector2d* heading_en,
                                    const RoadCandidates& roads, const StreetSectionSource* sections,
                                    TrenchStage& trench, const WlsOptions& wls, double gps_tow_s,
                                    double day_of_year, CandidateSolution& c) {
  const RoadProjection at_prior = c.plane.project(prior_enu_);
  const double along = std::clamp(at_prior.along_m, 0.0, c.plane.length_m);
  c.lateral_offset_m = lateral_offset_m(c.plane, heading_en);
  const Eigen::Vector3d start = c.plane.point(along, c.lateral_offset_m, prior_enu_.z());
  // Step 1: the candidate's own street section classifies and corrects the satellites.
  const RoadObservations* obs = &base_;
  if (options_.trench_per_candidate) {
    const SectionMatch match = section_for(c.plane, along, roads, sections);
    if (match.section) {
      const TrenchSummary t = trench.apply_in(match, ms, frame_.ecef(start), heading_en, wls, gps_tow_s,
                                              day_of_year, trench_set_, false);
      if (t.state == TrenchState::Applied) {
        apply_trench_to_observations(base_, trench.sats(), trench_set_, wls, trial_);
        obs = &trial_;
        c.trench_applied = true;
        c.dropped = static_cast<int>(base_.size() - trial_.size());
      }
    }
  }
  // Step 2: the constrained solution.
  const double lateral_sigma =
      std::max(0.5, c.plane.candidate.half_width_m * (c.lateral_offset_m == 0.0 ? 0.577 : 0.289));
  c.solution =
      options_.method == RoadMethod::UnknownElimination
          ? solve_unknown_elimination(*obs, c.plane, frame_, c.lateral_offset_m, start, prior_)
          : solve_plane_fusion(*obs, c.plane, frame_, c.lateral_offset_m, lateral_sigma, start, prior_);
  // How far this epoch's own fix (the prior) is from the vehicle's lane on the candidate: the
  // evidence nearest-segment matching uses, beside the residuals.
  const double beyond = std::max({0.0, -at_prior.along_m, at_prior.along_m - c.plane.length_m});
  c.prior_distance_m = std::hypot(at_prior.lateral_m - c.lateral_offset_m, beyond);
}

void MapAidedStage::mark_connected(const RoadCandidates& roads) {
  for (CandidateSolution& c : candidates_) {
    if (!have_previous_ || !c.valid) continue;
    const RoadPosition here{c.plane.candidate.key, c.solution.on_road.along_m};
    c.connected = c.plane.candidate.key == previous_.key ||
                  std::isfinite(roads.route_distance_m(previous_, here, options_.connect_reach_m));
  }
}

RoadMatch MapAidedStage::apply(const MeasurementSet& ms, const Eigen::Vector3d& prior_m,
                               const Eigen::Vector2d* heading_en, double time_s, const RoadCandidates& roads,
                               const StreetSectionSource* sections, TrenchStage& trench,
                               const WlsOptions& wls, double gps_tow_s, double day_of_year,
                               bool prior_predicted) {
  RoadMatch match;
  match.method = options_.method;
  chosen_ = -1;
  candidates_.clear();
  // Step 1: the road cache and its local tangent frame.
  const double radius = have_previous_ ? options_.candidate_radius_m : options_.search_radius_m;
  const int found = roads.candidates_near(prior_m, radius,
                                          std::span<RoadCandidate>(found_.data(), options_.max_candidates));
  match.candidates = found;
  if (found <= 0) {
    decoder_.skip(time_s);
    match.state = RoadState::NoCandidate;
    have_previous_ = false;
    return match;
  }
  frame_ = LocalTangentFrame::at(prior_m);
  prior_enu_ = Eigen::Vector3d::Zero();
  prior_ = prior_predicted
               ? RoadPrior{prior_enu_, options_.predicted_prior_sigma_h_m, options_.predicted_prior_sigma_v_m}
               : RoadPrior{};
  build_road_observations(ms, wls, gps_tow_s, day_of_year, prior_m, frame_, base_);
  // Step 2: one constrained solution per candidate, and its tests.
  const double tolerance =
      height_.known() ? options_.learned_height_tolerance_m : options_.validity.height_tolerance_m;
  bool off_height = false;
  for (int k = 0; k < found; ++k) {
    CandidateSolution& c = candidates_.push_back(CandidateSolution{});
    c.plane = make_road_plane(found_[k], frame_);
    solve_candidate(ms, heading_en, roads, sections, trench, wls, gps_tow_s, day_of_year, c);
    check_candidate(options_.validity, height_.offset_m(), tolerance, c);
    off_height |= c.solution.valid && c.inside && !c.height_ok;
    match.valid += c.valid;
  }
  height_.note_epoch(off_height && match.valid == 0);
  mark_connected(roads);
  // Step 3: the choice.
  chosen_ = options_.selection == RoadSelectionRule::Decoder
                ? decoder_.step(time_s, candidates_, roads, &match.margin)
                : select_by_residual(candidates_, &match.margin);
  if (chosen_ < 0) {
    match.state = RoadState::NoValid;
    have_previous_ = false;
    return match;
  }
  keep_chosen(ms, heading_en, roads, sections, trench, wls, gps_tow_s, day_of_year);
  const CandidateSolution& c = candidates_[chosen_];
  match.state = RoadState::Matched;
  match.key = c.plane.candidate.key;
  match.along_m = c.solution.on_road.along_m;
  match.lateral_m = c.solution.on_road.lateral_m;
  match.connected = c.connected;
  match.residual_norm = c.residual_norm;
  match.height_error_m = c.height_error_m;
  match.satellites = c.solution.rows;
  have_previous_ = true;
  previous_ = RoadPosition{match.key, match.along_m};
  return match;
}

void MapAidedStage::keep_chosen(const MeasurementSet& ms, const Eigen::Vector2d* heading_en,
                                const RoadCandidates& roads, const StreetSectionSource* sections,
                                TrenchStage& trench, const WlsOptions& wls, double gps_tow_s,
                                double day_of_year) {
  // The chosen candidate's trench once more, now learning the receiver's LOS law: its set is
  // what the estimator gets.
  const CandidateSolution& c = candidates_[chosen_];
  chosen_trench_ = TrenchSummary{};
  chosen_set_ = ms;
  if (!c.trench_applied) return;
  const RoadProjection at_prior = c.plane.project(prior_enu_);
  const double along = std::clamp(at_prior.along_m, 0.0, c.plane.length_m);
  const SectionMatch m = section_for(c.plane, along, roads, sections);
  const Eigen::Vector3d start = c.plane.point(along, c.lateral_offset_m, prior_enu_.z());
  chosen_trench_ =
      trench.apply_in(m, ms, frame_.ecef(start), heading_en, wls, gps_tow_s, day_of_year, chosen_set_, false);
  if (chosen_trench_.state != TrenchState::Applied) chosen_set_ = ms;
}

RoadRevision MapAidedStage::revision() const {
  RoadRevision r;
  if (options_.selection != RoadSelectionRule::Decoder || options_.decoder.lag_epochs == 0) return r;
  const SegmentDecision d = decoder_.decided(options_.decoder.lag_epochs);
  if (!d.valid) return r;
  r.valid = true;
  r.time_s = d.time_s;
  r.key = d.hypothesis.key;
  r.along_m = d.hypothesis.position.along_m;
  r.lateral_m = d.hypothesis.lateral_m;
  r.position_m = d.hypothesis.position_m;
  return r;
}

RoadConstraint MapAidedStage::constraint() const {
  const CandidateSolution& c = candidates_[chosen_];
  RoadConstraint r;
  r.point_m = frame_.ecef(c.plane.start_enu + c.lateral_offset_m * c.plane.normal);
  r.normal_ecef = frame_.ecef_direction(c.plane.normal);
  r.sigma_m = std::max(0.5, c.plane.candidate.half_width_m * (c.lateral_offset_m == 0.0 ? 0.577 : 0.289));
  return r;
}

RoadProjection MapAidedStage::locate(const Eigen::Vector3d& fix_m) const {
  return candidates_[chosen_].plane.project(frame_.enu(fix_m));
}

void MapAidedStage::learn_height(const Eigen::Vector3d& fix_m, bool well_determined) {
  if (chosen_ < 0 || !well_determined) return;
  const CandidateSolution& c = candidates_[chosen_];
  const RoadProjection p = c.plane.project(frame_.enu(fix_m));
  height_.add(p.up_m - c.plane.surface_up_m(p.along_m));
}

}  // namespace urbantoll::gnss
