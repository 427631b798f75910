// The route a vehicle drove, decoded from its fixes by one hidden Markov model over directed road
// positions (Newson & Krumm 2009; FMM; Valhalla Meili), settled online once the Viterbi paths agree.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "gnss/core/static_vector.hpp"
#include "tolling/map/road_network.hpp"

namespace urbantoll::matching {

struct RouteDecoderOptions {
  /// Candidate search radius around each fix [m] (horizontal): a filtered urban fix is within 2-5 m
  /// of the road it is on; 30 m keeps the true segment among the candidates of a 10 m outlier.
  double radius_m = 30.0;
  /// Most candidate segments per fix, nearest first; each gives one state per allowed direction.
  int max_candidates = 8;
  /// Emission: Gaussian on the fix-to-centre-line distance [m]. The filtered fixes of the
  /// simulated fleets lie 1-2 m from their lane line, which is itself 1.6 m right of the centre
  /// line on a two-lane road: tuned on London seed 101 (docs/results/map-matching.md, "Tuning").
  double sigma_m = 4.0;
  /// Emission: von Mises concentration of the angle between the filter's velocity and the
  /// state's direction of travel (log-likelihood kappa x (cos - 1): -2 kappa driving against it,
  /// -kappa across it). Only above heading_min_speed_mps: a slow vehicle's velocity is noise.
  double heading_kappa = 4.0;
  double heading_min_speed_mps = 2.0;
  /// Transition: exponential on |route distance - distance travelled| [m], the distance travelled
  /// being the filter's speed x dt when both fixes carry one (Doppler: ~0.1 m/s), else the
  /// straight distance between the fixes. What remains is the two fixes' along-road errors.
  double beta_m = 4.0;
  /// A route longer than max_speed_mps x dt + route_slack_m is impossible.
  double max_speed_mps = 50.0;
  double route_slack_m = 30.0;
  /// A route that differs from the distance travelled by more than this, or by half that
  /// distance, is no route the vehicle drove (across a gap in a canyon: 390 m routed in 12 s
  /// where the filter said 100 m); the chain breaks there and nothing is charged across it.
  /// 100 m: a block's detour, far above the along-track error of two fixes.
  double max_mismatch_m = 100.0;
  /// Log-likelihood cost of breaking the chain before a fix (nothing charged across the break):
  /// taken where every route to it costs more, as when the only connected path runs through
  /// states 30 m from their fixes. 25: the cost of a 100 m mismatch (max_mismatch_m / beta_m).
  double break_cost = 25.0;
  /// Backwards along one direction this far is along-track noise (a stopped vehicle's fixes
  /// wander by metres): the route is 0, not a loop round the block.
  double backward_tolerance_m = 8.0;
  /// Log-likelihood cost of turning back on a segment (a U-turn): rare, so one epoch of
  /// conflicting evidence is no reason for it, but a few of a vehicle driving back are.
  double u_turn_cost = 6.0;
  /// Longer than this between fixes with candidates [s], the route is unknown: the chain breaks.
  double max_gap_s = 60.0;
  /// Most epochs held before they are settled even without agreement (memory per vehicle: about
  /// 2 kB an epoch); the best path then decides the older half.
  int max_window = 240;
  /// A rival state no more than this far along the route from the decided one, either way, is
  /// the same place (the end of one piece and the start of the next, a fix projected past the
  /// node): it does not count against the route's certainty. 5 m, a fix's along-track error.
  double same_place_m = 5.0;
  /// A decided fix settles only this many epochs behind the newest, so that its margin weighs
  /// the road taken after it (a side street whose entry lies 0.1 m from the fix is a rival until
  /// the next fixes leave it behind). 5 s at urban speeds is 40-70 m, past any junction's extent.
  int margin_lag = 5;
  std::string validate() const;
  bool IsValid(std::string* why) const;
};

/// One fix of one vehicle, in time order.
struct RouteFix {
  std::int64_t time_ns = 0;
  std::uint64_t tag = 0;  // the caller's own reference, handed back with the settled fix
  Eigen::Vector3d ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector2d en_m = Eigen::Vector2d::Zero();  // the network's map frame
  bool has_velocity = false;
  Eigen::Vector2d velocity_en_mps = Eigen::Vector2d::Zero();
};

/// A directed place on the network: a segment, the distance from its from end, the way driven.
struct RouteState {
  std::uint32_t key = 0;
  double along_m = 0.0;
  std::int8_t dir = 1;      // +1 from -> to, -1 to -> from
  double distance_m = 0.0;  // from the fix to the segment (horizontal)
};

/// A fix whose state is decided for good.
struct SettledFix {
  std::uint64_t tag = 0;
  std::int64_t time_ns = 0;
  RouteState state;
  /// Log max-marginal lead of the decided state over the best rival, given every fix seen when it
  /// settled (infinity when it had none): how certain the route is there. A rival is a state on
  /// another segment or direction that is neither on the decided route from the epoch before to
  /// the epoch after nor within same_place_m of the decided state.
  double margin = 0.0;
  /// The rival the margin was measured against (has_rival false: none).
  bool has_rival = false;
  RouteState rival;
  /// First fix of a chain: no route joins it to the previous settled fix.
  bool chain_start = false;
  /// Why the chain broke before it (empty for the first chain): "too_long" (max_gap_s) or
  /// "no_route" (no candidate reachable from the previous fix's).
  const char* break_reason = "";
};

struct RouteDecoderSummary {
  std::uint64_t fixes = 0;         // added
  std::uint64_t no_candidate = 0;  // added with no segment within the radius
  std::uint64_t settled = 0;
  std::uint64_t chains = 0;
  std::uint64_t forced = 0;    // settlements without agreement (max_window)
  std::uint64_t max_held = 0;  // most epochs held at once
  std::string to_string() const;
};

/// Where a route between two directed states on different segments leaves the first (the end it
/// drives towards) and enters the second (the end it comes in by), and the metres it drives on each.
struct Handover {
  gnss::RoadPosition exit, entry;
  double exit_m = 0.0, enter_m = 0.0;
  double from_length_m = 0.0, to_length_m = 0.0;
};
Handover handover(const map::RoadNetwork& network, const RouteState& from, const RouteState& to);

/// Route distance driven from `from` (leaving it in its direction) to `to` (arriving in its
/// direction), at most max_m, with a U-turn on one segment allowed when `u_turn` (its cost is the
/// caller's). kUnreachable_m when none.
double directed_route_m(const map::RoadNetwork& network, const RouteState& from, const RouteState& to,
                        double max_m, double backward_tolerance_m, bool* u_turn);

class RouteDecoder {
 public:
  /// The network must outlive the decoder. Throws std::invalid_argument for invalid options.
  RouteDecoder(const map::RoadNetwork& network, const RouteDecoderOptions& options);

  /// The next fix (strictly later). Appends to `out` the fixes that settled. False when the fix
  /// had no candidate (it takes no part; its time counts in the gap).
  bool add(const RouteFix& fix, std::vector<SettledFix>& out);
  /// Settles every held fix by the best path (end of trip).
  void finish(std::vector<SettledFix>& out);
  /// Forgets everything held (a new trip) without settling it.
  void reset();
  /// Fixes held, not yet settled.
  std::size_t held() const { return window_.size(); }
  const RouteDecoderSummary& summary() const { return summary_; }

  static constexpr int kMaxStates = 16;

 private:
  struct Node {
    RouteState state;
    float emission = 0.0f;
    double score = 0.0;     // Viterbi forward log-likelihood
    std::int8_t back = -1;  // predecessor in the previous layer; -1 none (chain start), kRestart
  };
  struct Layer {
    std::int64_t time_ns = 0;
    std::uint64_t tag = 0;
    Eigen::Vector2d en_m = Eigen::Vector2d::Zero();
    double speed_mps = -1.0;  // < 0: unknown
    bool chain_start = false;
    const char* reason = "";
    gnss::StaticVector<Node, kMaxStates> nodes;
    std::array<float, kMaxStates * kMaxStates> trans{};  // [to * kMaxStates + from], from the previous layer
  };

  bool candidates(const RouteFix& fix, Layer& layer);
  float emission(const RouteFix& fix, const RouteState& s) const;
  double transition(const Node& from, const Node& to, double travelled_m, double reach_m) const;
  /// The Viterbi step into `cur` from `prev` over the transitions in cur.trans: each node's best
  /// predecessor or a break (break_cost), plus its emission. False when no node is reachable.
  bool relax(const Layer& prev, Layer& cur) const;
  /// A node's score once its best predecessor is known: a break instead where that costs less,
  /// then its emission. False when it stays unreachable.
  bool close_node(double prev_best, Node& to) const;
  bool link(Layer& cur);
  void settle_converged(std::vector<SettledFix>& out);
  /// Settles window_[0 .. count) along the path ending in node `last` of window_[count - 1].
  void settle(std::size_t count, int last, std::vector<SettledFix>& out);
  static int best_of(const Layer& layer);
  static double best_score(const Layer& layer);  // kImpossible when no node is reachable
  /// The node of layer l - 1 that node k of layer l follows (a break follows the best one).
  int predecessor(std::size_t l, int k) const;
  static constexpr std::int8_t kRestart = -2;  // Node::back: the chain broke before this node
  bool same_place(const RouteState& a, const RouteState& b, double near_m) const;
  bool on_route(const RouteState& a, const RouteState& r, const RouteState& b, double ab_m,
                double reach_m) const;

  const map::RoadNetwork& network_;
  RouteDecoderOptions options_;
  std::deque<Layer> window_;
  bool root_ = false;  // window_.front() is settled: the root the held layers link to
  bool any_settled_ = false;
  const char* pending_reason_ = "";
  RouteDecoderSummary summary_;
  std::vector<gnss::RoadCandidate> buffer_;
  std::vector<double> beta_;  // scratch: backward max-product messages
  std::vector<int> path_;     // scratch: the decided node per layer
};

}  // namespace urbantoll::matching
