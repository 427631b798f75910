// Baseline 1 of map matching: each fix (made without the map) on its nearest road segment,
// independently of the others; no direction, no continuity.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "tolling/map/road_network.hpp"
#include "tolling/matching/fix_sequence.hpp"

namespace urbantoll::matching {

struct NearestOptions {
  /// Farthest a fix may be from its segment (horizontally) [m]; beyond: unmatched. 30 m is about
  /// four sigmas of a 1-sigma 7 m urban GNSS fix, and the same default radius as the HMM's.
  double radius_m = 30.0;
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// One MatchedFix per input epoch, in order (chain_break never set). Throws std::invalid_argument
/// for invalid options. `summary` (optional) receives the counts.
std::vector<MatchedFix> match_nearest(const map::RoadNetwork& network, std::span<const TimedFix> fixes,
                                      const NearestOptions& options = {}, MatchSummary* summary = nullptr);

}  // namespace urbantoll::matching
