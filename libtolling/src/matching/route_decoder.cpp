// The route HMM: candidates -> emissions -> Viterbi link -> settle where the paths agree.
#include "tolling/matching/route_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace urbantoll::matching {

namespace {

constexpr double kImpossible = -std::numeric_limits<double>::infinity();
constexpr float kImpossibleF = -std::numeric_limits<float>::infinity();

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string RouteDecoderOptions::validate() const {
  if (!positive(radius_m)) return "route decoder: radius_m must be finite and > 0";
  if (max_candidates < 1 || max_candidates > RouteDecoder::kMaxStates / 2)
    return "route decoder: max_candidates must be in [1, " + std::to_string(RouteDecoder::kMaxStates / 2) +
           "]";
  if (!positive(sigma_m)) return "route decoder: sigma_m must be finite and > 0";
  if (!non_negative(heading_kappa) || !non_negative(heading_min_speed_mps))
    return "route decoder: heading_kappa and heading_min_speed_mps must be finite and >= 0";
  if (!positive(beta_m)) return "route decoder: beta_m must be finite and > 0";
  if (!positive(max_speed_mps) || !non_negative(route_slack_m))
    return "route decoder: max_speed_mps must be > 0 and route_slack_m >= 0";
  if (!non_negative(backward_tolerance_m)) return "route decoder: backward_tolerance_m must be >= 0";
  if (!positive(max_mismatch_m)) return "route decoder: max_mismatch_m must be finite and > 0";
  if (!positive(break_cost)) return "route decoder: break_cost must be finite and > 0";
  if (!non_negative(u_turn_cost)) return "route decoder: u_turn_cost must be >= 0";
  if (!positive(max_gap_s)) return "route decoder: max_gap_s must be finite and > 0";
  if (max_window < 2 || max_window > 100000) return "route decoder: max_window must be in [2, 100000]";
  if (!non_negative(same_place_m)) return "route decoder: same_place_m must be >= 0";
  if (margin_lag < 0 || margin_lag >= max_window)
    return "route decoder: margin_lag must be in [0, max_window)";
  return {};
}

bool RouteDecoderOptions::IsValid(std::string* why) const {
  const std::string e = validate();
  if (why) *why = e;
  return e.empty();
}

std::string RouteDecoderSummary::to_string() const {
  return "fixes " + std::to_string(fixes) + ", no candidate " + std::to_string(no_candidate) + ", settled " +
         std::to_string(settled) + ", chains " + std::to_string(chains) + ", forced " +
         std::to_string(forced) + ", most held " + std::to_string(max_held);
}

Handover handover(const map::RoadNetwork& network, const RouteState& from, const RouteState& to) {
  Handover h;
  h.from_length_m = network.segment_length_m(from.key);
  h.to_length_m = network.segment_length_m(to.key);
  h.exit = {from.key, from.dir > 0 ? h.from_length_m : 0.0};
  h.entry = {to.key, to.dir > 0 ? 0.0 : h.to_length_m};
  h.exit_m = std::max(from.dir > 0 ? h.from_length_m - from.along_m : from.along_m, 0.0);
  h.enter_m = std::max(to.dir > 0 ? to.along_m : h.to_length_m - to.along_m, 0.0);
  return h;
}

double directed_route_m(const map::RoadNetwork& network, const RouteState& from, const RouteState& to,
                        double max_m, double backward_tolerance_m, bool* u_turn) {
  if (u_turn) *u_turn = false;
  if (from.key == to.key) {
    if (from.dir == to.dir) {
      const double ahead = from.dir * (to.along_m - from.along_m);
      if (ahead >= -backward_tolerance_m) return ahead > max_m ? gnss::kUnreachable_m : std::max(ahead, 0.0);
    } else if (u_turn) {
      *u_turn = true;
      const double back = std::fabs(to.along_m - from.along_m);
      return back > max_m ? gnss::kUnreachable_m : back;
    }
  }
  const Handover h = handover(network, from, to);
  const double rest_m = max_m - h.exit_m - h.enter_m;
  if (rest_m < 0.0) return gnss::kUnreachable_m;
  const double between_m = network.route_distance_m(h.exit, h.entry, rest_m);
  if (!std::isfinite(between_m)) return gnss::kUnreachable_m;
  // The shortest way may turn back at the exit node along the segment just left, or reach the
  // entry node along the segment entered and turn there: a U-turn at a node (a 3 m junction stub
  // would otherwise be a free way back). Only a two-way segment at least as long as the way.
  if (u_turn) {
    const auto via = [&](std::uint32_t key, double len, const gnss::RoadPosition& a,
                         const gnss::RoadPosition& b) {
      if (network.segment(key).oneway || between_m < len - 1e-9) return false;
      const double rest = network.route_distance_m(a, b, rest_m);
      return std::isfinite(rest) && std::fabs(len + rest - between_m) < 1e-6;
    };
    const gnss::RoadPosition back{from.key, from.dir > 0 ? 0.0 : h.from_length_m};
    const gnss::RoadPosition far{to.key, to.dir > 0 ? h.to_length_m : 0.0};
    *u_turn = via(from.key, h.from_length_m, back, h.entry) || via(to.key, h.to_length_m, h.exit, far);
  }
  return h.exit_m + between_m + h.enter_m;
}

RouteDecoder::RouteDecoder(const map::RoadNetwork& network, const RouteDecoderOptions& options)
    : network_(network), options_(options), buffer_(static_cast<std::size_t>(options.max_candidates)) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
}

void RouteDecoder::reset() {
  window_.clear();
  root_ = false;
  any_settled_ = false;
  pending_reason_ = "";
}

float RouteDecoder::emission(const RouteFix& fix, const RouteState& s) const {
  const double z = s.distance_m / options_.sigma_m;
  double e = -0.5 * z * z;
  const double speed = fix.velocity_en_mps.norm();
  if (fix.has_velocity && speed > options_.heading_min_speed_mps && options_.heading_kappa > 0.0) {
    const Eigen::Vector2d d =
        network_.point_en(s.key, network_.segment_length_m(s.key)) - network_.point_en(s.key, 0.0);
    const double n = d.norm();
    if (n > 0.0) {
      const double cosine = s.dir * d.dot(fix.velocity_en_mps) / (n * speed);
      e += options_.heading_kappa * (cosine - 1.0);
    }
  }
  return static_cast<float>(e);
}

bool RouteDecoder::candidates(const RouteFix& fix, Layer& layer) {
  const int n = network_.candidates_near(fix.ecef_m, options_.radius_m, buffer_);
  for (int k = 0; k < n; ++k) {
    const gnss::RoadCandidate& c = buffer_[static_cast<std::size_t>(k)];
    const map::SegmentProjection p = network_.project(c.key, fix.ecef_m);
    for (const std::int8_t dir : {std::int8_t{1}, std::int8_t{-1}}) {
      if (dir < 0 && c.oneway) continue;
      Node node;
      node.state = RouteState{c.key, p.along_m, dir, p.distance_m};
      node.emission = emission(fix, node.state);
      layer.nodes.push_back(node);
    }
  }
  return !layer.nodes.empty();
}

double RouteDecoder::transition(const Node& from, const Node& to, double travelled_m, double reach_m) const {
  bool u_turn = false;
  const double route_m =
      directed_route_m(network_, from.state, to.state, reach_m, options_.backward_tolerance_m, &u_turn);
  if (!std::isfinite(route_m)) return kImpossible;
  const double mismatch_m = std::fabs(route_m - travelled_m);
  if (mismatch_m > std::max(options_.max_mismatch_m, 0.5 * travelled_m)) return kImpossible;
  return -mismatch_m / options_.beta_m - (u_turn ? options_.u_turn_cost : 0.0);
}

bool RouteDecoder::link(Layer& cur) {
  const Layer& prev = window_.back();
  // What the filter says was travelled, and the farthest route, are the same for every pair.
  const double dt_s = static_cast<double>(cur.time_ns - prev.time_ns) * 1e-9;
  const double travelled_m = prev.speed_mps >= 0.0 && cur.speed_mps >= 0.0
                                 ? 0.5 * (prev.speed_mps + cur.speed_mps) * dt_s
                                 : (cur.en_m - prev.en_m).norm();
  const double reach_m = options_.max_speed_mps * dt_s + options_.route_slack_m;
  // The forward scores take each transition at full precision; cur.trans keeps it as a float
  // for the backward messages and a forced settlement's re-decoding (relax).
  const double prev_best = best_score(prev);
  bool any = false;
  for (std::size_t j = 0; j < cur.nodes.size(); ++j) {
    Node& to = cur.nodes[j];
    to.score = kImpossible;
    to.back = -1;
    for (std::size_t i = 0; i < prev.nodes.size(); ++i) {
      const Node& from = prev.nodes[i];
      const double t = from.score == kImpossible ? kImpossible : transition(from, to, travelled_m, reach_m);
      cur.trans[j * kMaxStates + i] = t == kImpossible ? kImpossibleF : static_cast<float>(t);
      if (t != kImpossible && from.score + t > to.score) {
        to.score = from.score + t;
        to.back = static_cast<std::int8_t>(i);
      }
    }
    any |= close_node(prev_best, to);
  }
  if (!any) return false;
  const double top = cur.nodes[static_cast<std::size_t>(best_of(cur))].score;
  for (Node& n : cur.nodes)
    if (n.score != kImpossible) n.score -= top;
  return true;
}

bool RouteDecoder::relax(const Layer& prev, Layer& cur) const {
  const double prev_best = best_score(prev);
  bool any = false;
  for (std::size_t j = 0; j < cur.nodes.size(); ++j) {
    Node& to = cur.nodes[j];
    to.score = kImpossible;
    to.back = -1;
    for (std::size_t i = 0; i < prev.nodes.size(); ++i) {
      const float t = cur.trans[j * kMaxStates + i];
      if (prev.nodes[i].score == kImpossible || t == kImpossibleF) continue;
      if (prev.nodes[i].score + t > to.score) {
        to.score = prev.nodes[i].score + t;
        to.back = static_cast<std::int8_t>(i);
      }
    }
    any |= close_node(prev_best, to);
  }
  return any;
}

bool RouteDecoder::close_node(double prev_best, Node& to) const {
  // The chain may break before this state instead (a route no state explains): the best
  // previous score less break_cost.
  if (prev_best != kImpossible && prev_best - options_.break_cost > to.score) {
    to.score = prev_best - options_.break_cost;
    to.back = kRestart;
  }
  if (to.score == kImpossible) return false;
  to.score += to.emission;
  return true;
}

int RouteDecoder::predecessor(std::size_t l, int k) const {
  const int b = window_[l].nodes[static_cast<std::size_t>(k)].back;
  return b == kRestart ? best_of(window_[l - 1]) : b;
}

double RouteDecoder::best_score(const Layer& layer) {
  const int k = best_of(layer);
  return k >= 0 ? layer.nodes[static_cast<std::size_t>(k)].score : kImpossible;
}

int RouteDecoder::best_of(const Layer& layer) {
  int best = -1;
  for (int k = 0; k < static_cast<int>(layer.nodes.size()); ++k)
    if (layer.nodes[k].score != kImpossible && (best < 0 || layer.nodes[k].score > layer.nodes[best].score))
      best = k;
  return best;
}

bool RouteDecoder::same_place(const RouteState& a, const RouteState& b, double near_m) const {
  // The end of one piece and the start of the next one (a fix projected past a node): one place
  // on one route, not a rival route.
  if (a.dir != b.dir && a.key == b.key) return false;
  return directed_route_m(network_, a, b, near_m, 0.0, nullptr) <= near_m ||
         directed_route_m(network_, b, a, near_m, 0.0, nullptr) <= near_m;
}

bool RouteDecoder::on_route(const RouteState& a, const RouteState& r, const RouteState& b, double ab_m,
                            double reach_m) const {
  // r lies on the route from a to b when going through it is no longer (within 1 m: rounding of
  // the projections) than the route itself.
  if (!std::isfinite(ab_m)) return false;
  const double ar = directed_route_m(network_, a, r, reach_m, 0.0, nullptr);
  if (!std::isfinite(ar)) return false;
  const double rb = directed_route_m(network_, r, b, reach_m, 0.0, nullptr);
  return std::isfinite(rb) && ar + rb <= ab_m + 1.0;
}

bool RouteDecoder::add(const RouteFix& fix, std::vector<SettledFix>& out) {
  ++summary_.fixes;
  Layer layer;
  layer.time_ns = fix.time_ns;
  layer.tag = fix.tag;
  layer.en_m = fix.en_m;
  layer.speed_mps = fix.has_velocity ? fix.velocity_en_mps.norm() : -1.0;
  if (!candidates(fix, layer)) {
    ++summary_.no_candidate;
    return false;
  }
  // Step 1: join the chain, or start a new one (a long gap, no route from any held state).
  bool joined = false;
  if (!window_.empty()) {
    const double dt_s = static_cast<double>(fix.time_ns - window_.back().time_ns) * 1e-9;
    if (dt_s > options_.max_gap_s) {
      pending_reason_ = "too_long";
    } else if (!link(layer)) {
      pending_reason_ = "no_route";
    } else {
      joined = true;
    }
    if (!joined) {
      finish(out);
    }
  }
  if (!joined) {
    layer.chain_start = true;
    layer.reason = any_settled_ ? pending_reason_ : "";
    for (Node& n : layer.nodes) {
      n.score = n.emission;
      n.back = -1;
    }
    const double top = layer.nodes[static_cast<std::size_t>(best_of(layer))].score;
    for (Node& n : layer.nodes) n.score -= top;
    ++summary_.chains;
  }
  window_.push_back(layer);
  summary_.max_held = std::max<std::uint64_t>(summary_.max_held, window_.size());
  // Step 2: settle what every path now agrees on (or the older half of a window grown too long).
  settle_converged(out);
  return true;
}

void RouteDecoder::settle_converged(std::vector<SettledFix>& out) {
  const std::size_t first = root_ ? 1 : 0;
  if (window_.size() <= first) return;
  // Walk back from every live state of the newest layer until their best paths meet.
  gnss::StaticVector<int, kMaxStates> live, older;
  const Layer& newest = window_.back();
  for (int k = 0; k < static_cast<int>(newest.nodes.size()); ++k)
    if (newest.nodes[k].score != kImpossible) live.push_back(k);
  std::size_t l = window_.size() - 1;
  while (live.size() > 1 && l > first) {
    older.clear();
    for (const int k : live) {
      const int b = predecessor(l, k);
      if (b >= 0 && std::find(older.begin(), older.end(), b) == older.end()) older.push_back(b);
    }
    live = older;
    --l;
  }
  if (live.size() == 1) {
    // Decided up to layer l; settled only margin_lag epochs behind the newest, so that each
    // settled fix's margin sees the road taken after it.
    std::size_t count = l + 1;
    int k = live[0];
    const std::size_t lag = static_cast<std::size_t>(options_.margin_lag);
    while (count > first && count + lag > window_.size()) {
      k = predecessor(count - 1, k);
      --count;
    }
    if (count > first) settle(count, k, out);
    return;
  }
  if (window_.size() - first > static_cast<std::size_t>(options_.max_window)) {
    ++summary_.forced;
    // The best path ending now decides the older half; the rest is re-decoded from that point.
    int k = best_of(window_.back());
    const std::size_t keep = first + (window_.size() - first) / 2;
    for (std::size_t m = window_.size() - 1; m >= keep; --m) k = predecessor(m, k);
    settle(keep, k, out);
    // The root now holds one state: the layers after it follow from it alone.
    Layer& root = window_.front();
    for (int n = 0; n < static_cast<int>(root.nodes.size()); ++n)
      if (n != k) root.nodes[static_cast<std::size_t>(n)].score = kImpossible;
    for (std::size_t m = 1; m < window_.size(); ++m) relax(window_[m - 1], window_[m]);
  }
}

void RouteDecoder::settle(std::size_t count, int last, std::vector<SettledFix>& out) {
  const std::size_t first = root_ ? 1 : 0;
  if (count <= first || last < 0) return;
  // Backward max-product messages from the newest layer: beta_[l * kMaxStates + i].
  const std::size_t n = window_.size();
  beta_.assign(n * kMaxStates, kImpossible);
  for (std::size_t i = 0; i < window_[n - 1].nodes.size(); ++i) beta_[(n - 1) * kMaxStates + i] = 0.0;
  for (std::size_t l = n - 1; l-- > first;) {
    const Layer& next = window_[l + 1];
    for (std::size_t i = 0; i < window_[l].nodes.size(); ++i) {
      double b = kImpossible;
      for (std::size_t j = 0; j < next.nodes.size(); ++j) {
        const float t = next.trans[j * kMaxStates + i];
        const double bj = beta_[(l + 1) * kMaxStates + j];
        if (bj == kImpossible) continue;
        b = std::max(b, next.nodes[j].emission + bj - options_.break_cost);  // a break after it
        if (t == kImpossibleF) continue;
        b = std::max(b, static_cast<double>(t) + next.nodes[j].emission + bj);
      }
      beta_[l * kMaxStates + i] = b;
    }
  }
  // The decided path, traced back from `last`, and on through the held layers from the best
  // newest state (the same path where they overlap: every live path passes through `last`).
  std::vector<int>& path = path_;
  path.assign(n, -1);
  int k = best_of(window_[n - 1]);
  for (std::size_t l = n; l-- > count;) {
    path[l] = k;
    k = l > 0 ? predecessor(l, k) : -1;
  }
  k = last;
  for (std::size_t l = count; l-- > first;) {
    path[l] = k;
    k = l > 0 ? predecessor(l, k) : -1;
  }
  if (first > 0) path[0] = k >= 0 ? k : best_of(window_[0]);  // the root's decided state
  for (std::size_t l = first; l < count; ++l) {
    const Layer& layer = window_[l];
    const Node& d = layer.nodes[static_cast<std::size_t>(path[l])];
    const double mine = d.score + beta_[l * kMaxStates + static_cast<std::size_t>(path[l])];
    // The decided route from the epoch before to the epoch after: a rival on it is no rival.
    const std::size_t before = l > 0 && path[l - 1] >= 0 ? l - 1 : l,
                      after = l + 1 < n && path[l + 1] >= 0 ? l + 1 : l;
    const RouteState& a = window_[before].nodes[static_cast<std::size_t>(path[before])].state;
    const RouteState& b = window_[after].nodes[static_cast<std::size_t>(path[after])].state;
    const double reach = options_.max_speed_mps *
                             static_cast<double>(window_[after].time_ns - window_[before].time_ns) * 1e-9 +
                         options_.route_slack_m;
    const double ab = directed_route_m(network_, a, b, reach, options_.backward_tolerance_m, nullptr);
    double rival = kImpossible;
    int rival_node = -1;
    for (std::size_t i = 0; i < layer.nodes.size(); ++i) {
      const Node& o = layer.nodes[i];
      if (o.state.key == d.state.key && o.state.dir == d.state.dir) continue;
      if (o.score == kImpossible || beta_[l * kMaxStates + i] == kImpossible) continue;
      // At a chain's last fix no later fix tells consecutive pieces apart: twice the distance.
      const double near_m = after == l ? 2.0 * options_.same_place_m : options_.same_place_m;
      if (on_route(a, o.state, b, ab, reach) || same_place(d.state, o.state, near_m)) continue;
      if (o.score + beta_[l * kMaxStates + i] > rival) {
        rival = o.score + beta_[l * kMaxStates + i];
        rival_node = static_cast<int>(i);
      }
    }
    SettledFix s;
    s.tag = layer.tag;
    s.time_ns = layer.time_ns;
    s.state = d.state;
    s.margin = rival == kImpossible ? std::numeric_limits<double>::infinity() : mine - rival;
    s.has_rival = rival_node >= 0;
    if (s.has_rival) s.rival = layer.nodes[static_cast<std::size_t>(rival_node)].state;
    s.chain_start = layer.chain_start || d.back == kRestart;
    s.break_reason = d.back == kRestart ? "no_route" : layer.reason;
    out.push_back(s);
    ++summary_.settled;
    any_settled_ = true;
  }
  // Keep the last settled layer as the root the held ones link to.
  while (window_.size() > 1 && count > 1) {
    window_.pop_front();
    --count;
  }
  root_ = true;
}

void RouteDecoder::finish(std::vector<SettledFix>& out) {
  if (window_.empty()) return;
  const int best = best_of(window_.back());
  settle(window_.size(), best, out);
  window_.clear();
  root_ = false;
}

}  // namespace urbantoll::matching
