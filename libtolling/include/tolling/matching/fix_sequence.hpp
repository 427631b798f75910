// What the map-matching baselines read and write: timed ECEF fixes made without the map, and for
// each one the road segment it is matched to (how far along, how far off, the point on the road).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>

#include "gnss/map_aided/road_candidates.hpp"
#include "tolling/map/road_network.hpp"

namespace urbantoll::matching {

/// One epoch of a trip. Times only need a common origin (GPS seconds: week x 604800 + tow).
struct TimedFix {
  double time_s = 0.0;
  std::optional<Eigen::Vector3d> ecef_m;  // empty: the epoch has no fix (its row stays unmatched)
};

/// Where one epoch was matched. Unmatched: no fix, or no segment within the search radius.
struct MatchedFix {
  bool matched = false;
  std::uint32_t key = 0;    // index into the network's map().segments
  double along_m = 0.0;     // from the segment's from end to the matched point
  double lateral_m = 0.0;   // signed, positive right of from -> to (map::SegmentProjection)
  double distance_m = 0.0;  // horizontal distance from the fix to the matched point
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();  // ECEF of the matched point, on the road surface
  /// HMM only: this fix starts a new chain because the previous one could not be continued (a
  /// gap longer than the limit, time going back, or no drivable path). Never set on the first chain.
  bool chain_break = false;
};

/// Counts over one matched sequence.
struct MatchSummary {
  std::int64_t epochs = 0;        // input rows
  std::int64_t fixes = 0;         // rows with a fix
  std::int64_t matched = 0;       // fixes given a segment
  std::int64_t no_candidate = 0;  // fixes with no segment within the radius
  std::int64_t breaks = 0;        // HMM chain breaks (MatchedFix::chain_break)
  std::string to_string() const;
};

/// The match of `fix_m` onto candidate `c` of `network` (its projection and the point on the road).
MatchedFix match_onto(const map::RoadNetwork& network, const gnss::RoadCandidate& c,
                      const Eigen::Vector3d& fix_m);

/// Horizontal distance between two nearby ECEF points [m] (the difference without its component
/// along the local vertical at `a`; the geocentric vertical, off the normal by < 0.2 degree).
double horizontal_distance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

}  // namespace urbantoll::matching
