#include "gnss/map_aided/road_selection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbantoll::gnss {

std::string RoadValidityOptions::validate() const {
  if (!(projection_margin_m >= 0.0)) return "map-aided projection_margin_m must be >= 0";
  if (!(height_tolerance_m > 0.0)) return "map-aided height_tolerance_m must be > 0";
  return {};
}

void check_candidate(const RoadValidityOptions& o, double height_offset_m, double height_tolerance_m,
                     CandidateSolution& c) {
  const RoadSolution& s = c.solution;
  if (!s.valid) {
    c.inside = c.height_ok = c.valid = false;
    return;
  }
  const double along = s.on_road.along_m;
  c.outside_m = std::max({0.0, -along, along - c.plane.length_m});
  c.inside = c.outside_m <= o.projection_margin_m;
  c.height_error_m = s.on_road.up_m - (c.plane.surface_up_m(along) + height_offset_m);
  c.height_ok = std::fabs(c.height_error_m) <= height_tolerance_m;
  c.residual_norm = std::sqrt(s.weighted_sse);
  c.valid = c.inside && c.height_ok;
}

namespace {
bool better(const CandidateSolution& a, const CandidateSolution& b) {
  // 1 mm of residual norm is no evidence: equal norms (3 satellites, no redundancy) go to the
  // candidate nearer the prior.
  constexpr double kTie = 1e-3;
  if (a.residual_norm < b.residual_norm - kTie) return true;
  if (b.residual_norm < a.residual_norm - kTie) return false;
  // Consecutive pieces of one straight road constrain alike: the one the fix lies on wins.
  if (a.outside_m != b.outside_m) return a.outside_m < b.outside_m;
  return a.prior_distance_m < b.prior_distance_m;
}
}  // namespace

int select_by_residual(const CandidateSolutions& c, double* margin) {
  bool any_connected = false;
  for (const CandidateSolution& x : c) any_connected |= x.valid && x.connected;
  int best = -1, second = -1;
  for (int i = 0; i < static_cast<int>(c.size()); ++i) {
    if (!c[i].valid || (any_connected && !c[i].connected)) continue;
    if (best < 0 || better(c[i], c[best])) {
      second = best;
      best = i;
    } else if (second < 0 || better(c[i], c[second])) {
      second = i;
    }
  }
  if (margin)
    *margin = best >= 0 && second >= 0 ? c[second].residual_norm - c[best].residual_norm
                                       : std::numeric_limits<double>::infinity();
  return best;
}

}  // namespace urbantoll::gnss
