// Path building: a step per matched fix, from the path's current end to the fix's road position.
#include "tolling/charging/path_builder.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "tolling/charging/fix_evidence.hpp"

namespace urbantoll::charging {

namespace {

double path_length_m(const std::vector<map::PathPiece>& pieces) {
  double sum = 0.0;
  for (const map::PathPiece& p : pieces) sum += p.length_m();
  return sum;
}

}  // namespace

PathBuilder::PathBuilder(const map::RoadNetwork& network, const ChargingOptions& options)
    : network_(network), options_(options) {
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument("charging: " + e);
}

void PathBuilder::reset() {
  anchored_ = false;
  skipped_ = 0;
}

void PathBuilder::anchor(const ChargeFix& fix) {
  anchored_ = true;
  position_ = {*fix.segment, std::clamp(fix.along_m, 0.0, network_.segment_length_m(*fix.segment))};
  last_ = fix;
  skipped_ = 0;
}

PathStep PathBuilder::add(const ChargeFix& fix) {
  const bool matched =
      fix.valid && fix.segment && *fix.segment < network_.map().segments.size() && std::isfinite(fix.along_m);
  if (!matched) {
    skipped_ += anchored_;
    return {};
  }
  if (!anchored_) {
    anchor(fix);
    return {{}, std::nullopt, true};
  }
  const double dt_s = static_cast<double>(fix.time_ns - last_.time_ns) * 1e-9;
  return join(fix, dt_s);
}

PathGap PathBuilder::gap(const ChargeFix& fix, const char* reason, double network_m) const {
  PathGap g;
  g.start_ns = last_.time_ns;
  g.end_ns = fix.time_ns;
  g.reason = reason;
  g.skipped_fixes = skipped_;
  g.from_segment = network_.segment(position_.key).id;
  g.to_segment = network_.segment(*fix.segment).id;
  g.network_m = network_m;
  return g;
}

bool PathBuilder::against_travel(const map::PathPiece& piece, const ChargeFix& at) const {
  if (!(at.speed_mps > options_.reverse_speed_mps)) return false;  // unknown (NaN) or too slow
  const Eigen::Vector2d d =
      network_.point_en(piece.key, network_.segment_length_m(piece.key)) - network_.point_en(piece.key, 0.0);
  const double sign = piece.to_along_m > piece.from_along_m ? 1.0 : -1.0;
  return sign * d.dot(Eigen::Vector2d(at.vel_e_mps, at.vel_n_mps)) < 0.0;
}

PathStep PathBuilder::join(const ChargeFix& fix, double dt_s) {
  const gnss::RoadPosition to{*fix.segment,
                              std::clamp(fix.along_m, 0.0, network_.segment_length_m(*fix.segment))};
  PathStep step;
  step.used = true;
  const bool bridged = skipped_ > 0 || dt_s > options_.max_fix_interval_s;
  // A vehicle that has not moved past the deadband stands, however long the silence was.
  const double near_m = network_.route_distance_m(position_, to, options_.stationary_deadband_m);
  const bool stopped =
      last_.speed_mps < options_.stopped_speed_mps && fix.speed_mps < options_.stopped_speed_mps;
  const bool standing = stopped || near_m == 0.0 || near_m < options_.stationary_deadband_m;
  if (standing) {
    last_ = fix;
    skipped_ = 0;
    return step;
  }
  if (dt_s > options_.bridge_max_s) {
    step.gap = gap(fix, "too_long", -1.0);
    anchor(fix);
    return step;
  }
  const auto path =
      network_.route_path(position_, to, options_.max_speed_mps * dt_s + options_.route_slack_m);
  if (!path) {
    step.gap = gap(fix, "implausible_speed", -1.0);
    anchor(fix);
    return step;
  }
  if (path->size() == 1 && against_travel(path->front(), last_) && against_travel(path->front(), fix)) {
    last_ = fix;  // along-track noise behind the vehicle (ChargingOptions::reverse_speed_mps): wait
    skipped_ = 0;
    return step;
  }
  const double length_m = path_length_m(*path);
  const double hop_m =
      (network_.point_en(to.key, to.along_m) - network_.point_en(position_.key, position_.along_m)).norm();
  if (hop_m <= options_.detour_max_hop_m && length_m > hop_m + options_.detour_slack_m) {
    // Noise (ChargingOptions::detour_max_hop_m). Behind the charged position (it is a short route
    // from the new fix): the vehicle stands there, the position stays ahead. Elsewhere (a junction
    // fix labelled past the exit, the next one on the exit road): the position moves to the fix.
    ++detours_;
    const double back_m = network_.route_distance_m(to, position_, hop_m + options_.detour_slack_m);
    if (back_m <= hop_m + options_.detour_slack_m) {
      last_ = fix;
      skipped_ = 0;
    } else {
      anchor(fix);
    }
    return step;
  }
  if (bridged && length_m > options_.bridge_max_m) {
    step.gap = gap(fix, "too_far", length_m);
    anchor(fix);
    return step;
  }
  const FixEvidence e0 = assess(last_, options_), e1 = assess(fix, options_);
  Evidence evidence = e0.good() && e1.good() ? Evidence::Good : Evidence::Degraded;
  if (bridged) evidence = Evidence::Bridged;
  const double uncertainty_m =
      std::max(position_uncertainty_m(last_, options_), position_uncertainty_m(fix, options_));
  ++steps_;
  TimedPiece like;
  like.evidence = evidence;
  like.step = steps_;
  like.failed_start = e0.failed;
  like.failed_end = e1.failed;
  like.uncertainty_m = uncertainty_m;
  append_step(*path, last_.time_ns, fix.time_ns, like, step.pieces);
  anchor(fix);
  return step;
}

}  // namespace urbantoll::charging
