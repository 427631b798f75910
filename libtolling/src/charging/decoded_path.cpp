// Decoded path: fix -> route decoder -> settled fixes -> pieces along the route between them.
#include "tolling/charging/decoded_path.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gnss/core/constants.hpp"
#include "gnss/core/static_vector.hpp"
#include "gnss/frames/frames.hpp"
#include "tolling/charging/fix_evidence.hpp"

namespace urbantoll::charging {

namespace {

void push_piece(std::vector<map::PathPiece>& out, std::uint32_t key, double from_m, double to_m) {
  if (from_m != to_m) out.push_back({key, from_m, to_m});
}

const ChargingOptions& checked(const ChargingOptions& o) {
  if (const std::string e = o.validate(); !e.empty()) throw std::invalid_argument("charging: " + e);
  return o;
}

/// The decoder breaks the route where the charging stops bridging.
matching::RouteDecoderOptions decoder_options(const ChargingOptions& o) {
  matching::RouteDecoderOptions r = o.route;
  r.max_gap_s = o.bridge_max_s;
  return r;
}

}  // namespace

std::optional<std::vector<map::PathPiece>> route_pieces(const map::RoadNetwork& network,
                                                        const matching::RouteState& from,
                                                        const matching::RouteState& to, double max_m) {
  std::vector<map::PathPiece> out;
  if (from.key == to.key) {
    // Same direction: ahead, or behind (the decoder kept the vehicle there: noise, the end
    // stays); the other direction: a U-turn.
    const double ahead = from.dir * (to.along_m - from.along_m);
    if (from.dir != to.dir || ahead > 0.0) push_piece(out, from.key, from.along_m, to.along_m);
    return out;
  }
  const matching::Handover h = matching::handover(network, from, to);
  const double rest_m = max_m - h.exit_m - h.enter_m;
  if (rest_m < 0.0) return std::nullopt;
  const auto between = network.route_path(h.exit, h.entry, rest_m);
  if (!between) return std::nullopt;
  push_piece(out, from.key, from.along_m, h.exit.along_m);
  for (const map::PathPiece& p : *between) push_piece(out, p.key, p.from_along_m, p.to_along_m);
  push_piece(out, to.key, h.entry.along_m, to.along_m);
  return out;
}

DecodedPath::DecodedPath(const map::RoadNetwork& network, const map::LocalFrame& frame,
                         const ChargingOptions& options)
    : network_(network),
      frame_(frame),
      options_(checked(options)),
      decoder_(network, decoder_options(options_)) {}

void DecodedPath::reset() {
  decoder_.reset();
  pending_.clear();
  skipped_ = 0;
  anchored_ = false;
}

bool DecodedPath::add(const ChargeFix& fix, std::vector<PathStep>& out) {
  const bool has_position = fix.valid && std::isfinite(fix.lat_deg) && std::isfinite(fix.lon_deg);
  if (!has_position) {
    ++skipped_;
    return false;
  }
  // Step 1: the fix in the network's frame, on the road surface (candidates are horizontal).
  gnss::Geodetic g;
  g.lat_rad = fix.lat_deg * gnss::kDegToRad;
  g.lon_rad = fix.lon_deg * gnss::kDegToRad;
  g.height_m = network_.options().road_height_m.value_or(network_.map().origin.height_m);
  matching::RouteFix r;
  r.time_ns = fix.time_ns;
  r.tag = next_tag_;
  r.ecef_m = gnss::geodetic_to_ecef(g);
  r.en_m = frame_.to_en(g.lat_rad, g.lon_rad);
  r.has_velocity = std::isfinite(fix.vel_e_mps) && std::isfinite(fix.vel_n_mps);
  if (r.has_velocity) r.velocity_en_mps = Eigen::Vector2d(fix.vel_e_mps, fix.vel_n_mps);
  // Step 2: decode; what settled becomes path.
  settled_.clear();
  const bool used = decoder_.add(r, settled_);
  if (used) {
    pending_.push_back({next_tag_, fix, skipped_});
    ++next_tag_;
    skipped_ = 0;
  } else {
    ++skipped_;
  }
  for (const matching::SettledFix& s : settled_) on_settled(s, out);
  return used;
}

void DecodedPath::finish(std::vector<PathStep>& out) {
  settled_.clear();
  decoder_.finish(settled_);
  for (const matching::SettledFix& s : settled_) on_settled(s, out);
}

void DecodedPath::anchor(const matching::SettledFix& s, const ChargeFix& fix) {
  anchored_ = true;
  end_ = s.state;
  remember(s, fix);
}

void DecodedPath::remember(const matching::SettledFix& s, const ChargeFix& fix) {
  last_ = fix;
  last_margin_ = s.margin;
  last_has_rival_ = s.has_rival;
  last_rival_ = s.rival;
}

PathGap DecodedPath::gap(const ChargeFix& fix, const matching::RouteState& to, const char* reason,
                         int skipped, double network_m) const {
  PathGap g;
  g.start_ns = last_.time_ns;
  g.end_ns = fix.time_ns;
  g.reason = reason;
  g.skipped_fixes = skipped;
  g.from_segment = network_.segment(end_.key).id;
  g.to_segment = network_.segment(to.key).id;
  g.network_m = network_m;
  return g;
}

void DecodedPath::on_settled(const matching::SettledFix& s, std::vector<PathStep>& out) {
  // Every fix the decoder holds is pending, and it settles them in order.
  while (!pending_.empty() && pending_.front().tag < s.tag) pending_.pop_front();
  if (pending_.empty() || pending_.front().tag != s.tag) return;
  const Pending p = pending_.front();
  pending_.pop_front();
  const ChargeFix& fix = p.fix;
  PathStep step;
  step.used = true;
  if (!anchored_ || s.chain_start) {
    if (anchored_)
      step.gap = gap(fix, s.state, s.break_reason[0] ? s.break_reason : "no_route", p.skipped, -1.0);
    anchor(s, fix);
    out.push_back(std::move(step));
    return;
  }
  const double dt_s = static_cast<double>(fix.time_ns - last_.time_ns) * 1e-9;
  // A vehicle whose filter says it stands has not moved, whatever its fixes' noise says.
  const bool stopped =
      last_.speed_mps < options_.stopped_speed_mps && fix.speed_mps < options_.stopped_speed_mps;
  const double reach_m = options_.max_speed_mps * dt_s + options_.route_slack_m;
  const auto pieces = stopped ? std::optional<std::vector<map::PathPiece>>(std::vector<map::PathPiece>{})
                              : route_pieces(network_, end_, s.state, reach_m);
  if (!pieces) {
    step.gap = gap(fix, s.state, "implausible_speed", p.skipped, -1.0);
    anchor(s, fix);
    out.push_back(std::move(step));
    return;
  }
  if (pieces->empty()) {  // standing, or noise behind the path's end: the end stays
    remember(s, fix);
    out.push_back(std::move(step));
    return;
  }
  double length_m = 0.0;
  for (const map::PathPiece& q : *pieces) length_m += q.length_m();
  const bool bridged = p.skipped > 0 || dt_s > options_.max_fix_interval_s;
  if (bridged && length_m > options_.bridge_max_m) {
    step.gap = gap(fix, s.state, "too_far", p.skipped, length_m);
    anchor(s, fix);
    out.push_back(std::move(step));
    return;
  }
  // The evidence: is this step's length certain? It is where the route is (its lead over any
  // rival at both ends, ChargingOptions::certain_margin).
  const FixEvidence e0 = assess(last_, options_), e1 = assess(fix, options_);
  // Where the route is unsure, the rival routes of this step (from the rival at either end, or
  // between the two rivals) say how unsure its length is: within certain_length_m (or the
  // fraction) of the decoded length, the metres are good (a parallel piece through the same
  // junction: the label is unsure, the distance is not); else degraded, and the shortest rival
  // bounds what the vehicle drove at least (lower_bound's deduction). A rival no route reaches
  // from here says nothing of the length: the fixes' own position uncertainty is deducted.
  const bool start_certain = last_margin_ >= options_.certain_margin;
  const bool end_certain = s.margin >= options_.certain_margin;
  gnss::StaticVector<double, 3> alternatives;
  const auto alternative = [&](const matching::RouteState& from, const matching::RouteState& to) {
    const double alt =
        matching::directed_route_m(network_, from, to, reach_m, options_.route.backward_tolerance_m, nullptr);
    if (std::isfinite(alt)) alternatives.push_back(alt);
  };
  if (!start_certain && last_has_rival_) alternative(last_rival_, s.state);
  if (!end_certain && s.has_rival) alternative(end_, s.rival);
  if (!start_certain && !end_certain && last_has_rival_ && s.has_rival) alternative(last_rival_, s.rival);
  double shortest_m = length_m, spread_m = 0.0;
  for (const double alt : alternatives) {
    shortest_m = std::min(shortest_m, alt);
    spread_m = std::max(spread_m, std::fabs(alt - length_m));
  }
  const bool sure_length =
      !alternatives.empty() &&
      spread_m <= std::max(options_.certain_length_m, options_.certain_length_fraction * length_m);
  const bool certain = (start_certain && end_certain) || sure_length;
  Evidence evidence = certain ? Evidence::Good : Evidence::Degraded;
  if (bridged) evidence = Evidence::Bridged;
  // What the vehicle drove at least on this step: the shortest rival route, or what the tracking
  // filter's Doppler speed proves (its mean less doppler_speed_sigma_mps x 3, times dt), the larger
  // of those known; neither known: the fixes' own position uncertainty.
  double proven_m = alternatives.empty() ? -1.0 : shortest_m;
  if (std::isfinite(last_.speed_mps) && std::isfinite(fix.speed_mps))
    proven_m = std::max(
        proven_m, (0.5 * (last_.speed_mps + fix.speed_mps) - 3.0 * options_.doppler_speed_sigma_mps) * dt_s);
  const double uncertainty_m = certain || proven_m < 0.0 ? std::max(position_uncertainty_m(last_, options_),
                                                                    position_uncertainty_m(fix, options_))
                                                         : std::max(0.0, length_m - proven_m);
  ++steps_;
  TimedPiece like;
  like.evidence = evidence;
  like.step = steps_;
  like.failed_start = e0.failed;
  like.failed_end = e1.failed;
  like.uncertainty_m = uncertainty_m;
  append_step(*pieces, last_.time_ns, fix.time_ns, like, step.pieces);
  anchor(s, fix);
  out.push_back(std::move(step));
}

}  // namespace urbantoll::charging
