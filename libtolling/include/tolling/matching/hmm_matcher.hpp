// Baseline 2 of map matching: a hidden Markov model over the road segments near each fix (Newson &
// Krumm 2009, as FMM and Valhalla's Meili do it), decoded by Viterbi over the whole trip.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tolling/map/road_network.hpp"
#include "tolling/matching/fix_sequence.hpp"

namespace urbantoll::matching {

enum class HmmMode {
  Offline,  // Viterbi over the whole sequence, then back-tracking (FMM): each fix knows the future
  Online,   // lag 0: each fix gets the best state given the fixes up to it (no back-tracking)
};

struct HmmOptions {
  /// Candidate search radius around each fix [m] (horizontal). 30 m is about four sigmas of a
  /// 7 m urban fix: the true segment is almost always among the candidates.
  double radius_m = 30.0;
  /// Most candidates kept per fix (the nearest). 10 bounds the Viterbi step to 100 route look-ups
  /// per fix; in central London 30 m rarely holds more segments than that.
  int max_candidates = 10;
  /// Emission: Gaussian on the fix-to-segment distance with this sigma [m]. Newson & Krumm fit
  /// 4.07 m to their data; 5 m matches the 3-8 m noise of single-frequency fixes in a city.
  double sigma_m = 5.0;
  /// Transition: exponential on |route distance - straight distance| with this scale [m]. Between
  /// two 1 Hz fixes that difference is mostly the fixes' own noise (about sigma x sqrt(2) per
  /// axis), so a scale of the order of sigma. On the London test drives the share of epochs off
  /// the route is flat from 3 to 20 m; the exact segment gains under 1 point from 5 to 20 m.
  double beta_m = 5.0;
  /// Fastest plausible speed [m/s]: a route longer than this x dt + route_slack_m is not searched
  /// (the transition is impossible). 30 m/s (108 km/h) is above any urban limit.
  double max_speed_mps = 30.0;
  /// Added to max_speed_mps x dt [m]: the two fixes' noise can make the projected route longer
  /// than the true one by up to about two radii; 2 x radius_m covers it.
  double route_slack_m = 60.0;
  /// A gap between consecutive fixes longer than this [s] breaks the chain (the vehicle may have
  /// gone anywhere). 10 s: at 1 Hz, ten epochs lost, beyond a tunnel's or a short outage.
  double max_gap_s = 10.0;
  /// Backward movement along one segment up to this [m] between consecutive fixes is noise, not a
  /// U-turn, and is allowed on a one-way segment too (as FMM's reverse_tolerance, there a fraction
  /// of the edge length). 2 sigma.
  double backward_tolerance_m = 10.0;
  HmmMode mode = HmmMode::Offline;
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// One MatchedFix per input epoch, in order. Fixes with no candidate stay unmatched and do not
/// break the chain (their time counts in the gap). Throws std::invalid_argument for invalid
/// options. `summary` (optional) receives the counts. Allocates the trellis (candidates per fix).
std::vector<MatchedFix> match_hmm(const map::RoadNetwork& network, std::span<const TimedFix> fixes,
                                  const HmmOptions& options = {}, MatchSummary* summary = nullptr);

}  // namespace urbantoll::matching
