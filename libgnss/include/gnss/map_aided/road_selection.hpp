// Residual-based road selection (Fouque & Bonnifait §4): per candidate segment a constrained
// solution; keep those that project inside the segment at the road's height; the smallest residual wins.
#pragma once

#include <cstdint>
#include <limits>
#include <string>

#include "gnss/core/static_vector.hpp"
#include "gnss/map_aided/road_solution.hpp"

namespace urbantoll::gnss {

/// The most candidate segments one epoch considers.
inline constexpr int kMaxRoadCandidates = 16;

/// One candidate's constrained solution and its tests.
struct CandidateSolution {
  RoadPlane plane;
  RoadSolution solution;
  double lateral_offset_m = 0.0;  // where across the road the constraint put the vehicle
  bool inside = false;            // projects inside the segment (within the junction margin)
  bool height_ok = false;         // its height is near the road's
  bool valid = false;             // solved, inside and at the road's height
  bool connected = false;         // the previous epoch's segment, or reachable from it within reach
  double height_error_m = 0.0;    // solution up - (road surface + antenna height)
  double prior_distance_m = 0.0;  // horizontal, from the prior to the candidate's lane line
  double outside_m = 0.0;         // how far the solution projects before the start or past the end
  double residual_norm = 0.0;     // sqrt of the weighted sum of squares (pseudoranges and plane row)
  bool trench_applied = false;    // the candidate's own street section classified the satellites
  int dropped = 0;                // satellites its trench left out
};
using CandidateSolutions = StaticVector<CandidateSolution, kMaxRoadCandidates>;

struct RoadValidityOptions {
  /// A fix may project this far before the start or past the end of its segment and still be
  /// on it: junctions have an extent, and a 1 s fix of a car is noisy by metres along the road.
  double projection_margin_m = 5.0;
  /// |height error| allowed before the vehicle's height above the nominal road is learned.
  /// Infinity (no test): an OSM map's roads lie at one assumed height, tens of metres off the real
  /// surface where terrain or geoid differ; the stage then uses learned_height_tolerance_m. A map
  /// with surveyed road heights may set a finite value (15 m: an urban fix's vertical noise).
  double height_tolerance_m = std::numeric_limits<double>::infinity();
  std::string validate() const;
};

/// Marks inside / height_ok / valid given the road surface offset (antenna plus the nominal
/// surface's error, learned per vehicle).
void check_candidate(const RoadValidityOptions& o, double height_offset_m, double height_tolerance_m,
                     CandidateSolution& c);

/// The paper's choice among the valid candidates: the smallest residual norm, among those
/// connected to the previous segment when there are any (§4.3); ties to the nearest to the prior.
/// Returns the index into `c`, or -1 when none is valid. `margin` gets the second-best residual
/// norm minus the best (infinity with a single valid candidate).
int select_by_residual(const CandidateSolutions& c, double* margin);

}  // namespace urbantoll::gnss
