#include "tolling/matching/nearest_matcher.hpp"

#include <array>
#include <cmath>
#include <stdexcept>

namespace urbantoll::matching {

std::string NearestOptions::validate() const {
  if (!(std::isfinite(radius_m) && radius_m > 0.0)) return "nearest matcher: radius_m must be finite and > 0";
  return {};
}

std::vector<MatchedFix> match_nearest(const map::RoadNetwork& network, std::span<const TimedFix> fixes,
                                      const NearestOptions& options, MatchSummary* summary) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument(why);
  MatchSummary sum;
  std::vector<MatchedFix> out(fixes.size());
  std::array<gnss::RoadCandidate, 1> best{};
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    ++sum.epochs;
    if (!fixes[i].ecef_m) continue;
    ++sum.fixes;
    if (network.candidates_near(*fixes[i].ecef_m, options.radius_m, best) == 0) {
      ++sum.no_candidate;
      continue;
    }
    out[i] = match_onto(network, best[0], *fixes[i].ecef_m);
    ++sum.matched;
  }
  if (summary) *summary = sum;
  return out;
}

}  // namespace urbantoll::matching
