#include "tolling/matching/hmm_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

namespace urbantoll::matching {

namespace {

constexpr double kImpossible = -std::numeric_limits<double>::infinity();

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

/// One candidate of one fix in the trellis.
struct State {
  MatchedFix match;
  double score = kImpossible;  // best log-probability of a path ending here (up to a constant)
  std::int32_t back = -1;      // index of the predecessor in the previous layer's states
};

/// The candidates of one fix that has any.
struct Layer {
  std::size_t row = 0;             // input index
  std::size_t begin = 0, end = 0;  // its states
  double time_s = 0.0;
  Eigen::Vector3d fix_m = Eigen::Vector3d::Zero();
  bool chain_start = false;
};

class Trellis {
 public:
  Trellis(const map::RoadNetwork& network, const HmmOptions& o)
      : net_(network), o_(o), buffer_(static_cast<std::size_t>(o.max_candidates)) {}

  /// Adds fix `row`; false when it has no candidate.
  bool add(std::size_t row, const TimedFix& fix) {
    const int n = net_.candidates_near(*fix.ecef_m, o_.radius_m, buffer_);
    if (n == 0) return false;
    Layer layer{row,        states_.size(), states_.size() + static_cast<std::size_t>(n),
                fix.time_s, *fix.ecef_m,    false};
    for (int k = 0; k < n; ++k)
      states_.push_back({match_onto(net_, buffer_[static_cast<std::size_t>(k)], *fix.ecef_m)});
    const bool linked = !layers_.empty() && link(layers_.back(), layer);
    if (!linked) start_chain(layer);
    layers_.push_back(layer);
    return true;
  }

  /// Best state of the newest layer (online output).
  const State& best_of_last() const { return states_[argmax(layers_.back())]; }
  const std::vector<Layer>& layers() const { return layers_; }

  /// Viterbi back-tracking: the decoded state index of every layer.
  std::vector<std::size_t> decode() const {
    std::vector<std::size_t> pick(layers_.size());
    std::int32_t next = -1;
    for (std::size_t l = layers_.size(); l-- > 0;) {
      const Layer& layer = layers_[l];
      pick[l] = next >= 0 ? layer.begin + static_cast<std::size_t>(next) : argmax(layer);
      next = layer.chain_start ? -1 : states_[pick[l]].back;
    }
    return pick;
  }
  const State& state(std::size_t i) const { return states_[i]; }

 private:
  double emission(const MatchedFix& m) const {
    const double z = m.distance_m / o_.sigma_m;
    return -0.5 * z * z;
  }

  void start_chain(Layer& layer) {
    layer.chain_start = true;
    for (std::size_t j = layer.begin; j < layer.end; ++j) {
      states_[j].score = emission(states_[j].match);
      states_[j].back = -1;
    }
  }

  /// Route distance with the backward tolerance on one segment.
  double route_m(const MatchedFix& a, const MatchedFix& b, double max_m) const {
    if (a.key == b.key && b.along_m < a.along_m && a.along_m - b.along_m <= o_.backward_tolerance_m)
      return a.along_m - b.along_m;
    return net_.route_distance_m({a.key, a.along_m}, {b.key, b.along_m}, max_m);
  }

  /// Viterbi step from `prev` into `cur`; false when no state of `cur` is reachable.
  bool link(const Layer& prev, Layer& cur) {
    const double dt_s = cur.time_s - prev.time_s;
    if (!(dt_s >= 0.0 && dt_s <= o_.max_gap_s)) return false;
    const double max_route_m = o_.max_speed_mps * dt_s + o_.route_slack_m;
    const double straight_m = horizontal_distance_m(prev.fix_m, cur.fix_m);
    bool any = false;
    for (std::size_t j = cur.begin; j < cur.end; ++j) {
      State& s = states_[j];
      s.score = kImpossible;
      for (std::size_t i = prev.begin; i < prev.end; ++i) {
        const State& p = states_[i];
        if (p.score == kImpossible) continue;
        const double r = route_m(p.match, s.match, max_route_m);
        if (r == gnss::kUnreachable_m) continue;
        const double score = p.score - std::abs(r - straight_m) / o_.beta_m;
        if (score > s.score) {
          s.score = score;
          s.back = static_cast<std::int32_t>(i - prev.begin);
        }
      }
      if (s.score != kImpossible) {
        s.score += emission(s.match);
        any = true;
      }
    }
    if (any) normalise(cur);
    return any;
  }

  /// Keeps scores near 0 over long trips (the best state of each layer at 0).
  void normalise(const Layer& layer) {
    const double top = states_[argmax(layer)].score;
    for (std::size_t j = layer.begin; j < layer.end; ++j)
      if (states_[j].score != kImpossible) states_[j].score -= top;
  }

  std::size_t argmax(const Layer& layer) const {
    std::size_t best = layer.begin;
    for (std::size_t j = layer.begin + 1; j < layer.end; ++j)
      if (states_[j].score > states_[best].score) best = j;
    return best;
  }

  const map::RoadNetwork& net_;
  const HmmOptions& o_;
  std::vector<gnss::RoadCandidate> buffer_;
  std::vector<State> states_;
  std::vector<Layer> layers_;
};

}  // namespace

std::string HmmOptions::validate() const {
  if (!positive(radius_m)) return "hmm matcher: radius_m must be finite and > 0";
  if (max_candidates < 1 || max_candidates > 1000) return "hmm matcher: max_candidates must be in [1, 1000]";
  if (!positive(sigma_m)) return "hmm matcher: sigma_m must be finite and > 0";
  if (!positive(beta_m)) return "hmm matcher: beta_m must be finite and > 0";
  if (!positive(max_speed_mps)) return "hmm matcher: max_speed_mps must be finite and > 0";
  if (!(std::isfinite(route_slack_m) && route_slack_m >= 0.0))
    return "hmm matcher: route_slack_m must be finite and >= 0";
  if (!(std::isfinite(max_gap_s) && max_gap_s >= 0.0))
    return "hmm matcher: max_gap_s must be finite and >= 0";
  if (!(std::isfinite(backward_tolerance_m) && backward_tolerance_m >= 0.0))
    return "hmm matcher: backward_tolerance_m must be finite and >= 0";
  if (mode != HmmMode::Offline && mode != HmmMode::Online) return "hmm matcher: unknown mode";
  return {};
}

std::vector<MatchedFix> match_hmm(const map::RoadNetwork& network, std::span<const TimedFix> fixes,
                                  const HmmOptions& options, MatchSummary* summary) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument(why);
  MatchSummary sum;
  std::vector<MatchedFix> out(fixes.size());
  Trellis trellis(network, options);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    ++sum.epochs;
    if (!fixes[i].ecef_m) continue;
    ++sum.fixes;
    if (!trellis.add(i, fixes[i])) {
      ++sum.no_candidate;
      continue;
    }
    if (options.mode == HmmMode::Online) out[i] = trellis.best_of_last().match;
  }
  const auto& layers = trellis.layers();
  if (options.mode == HmmMode::Offline) {
    const std::vector<std::size_t> pick = trellis.decode();
    for (std::size_t l = 0; l < layers.size(); ++l) out[layers[l].row] = trellis.state(pick[l]).match;
  }
  for (std::size_t l = 1; l < layers.size(); ++l) {
    out[layers[l].row].chain_break = layers[l].chain_start;
    sum.breaks += layers[l].chain_start ? 1 : 0;
  }
  sum.matched = static_cast<std::int64_t>(layers.size());
  if (summary) *summary = sum;
  return out;
}

}  // namespace urbantoll::matching
