// Zone clipping of the driven path: each timed piece's line (map frame) clipped with
// PlanarZones::clip into the parts inside each zone, times interpolated along the piece, and the
// boundary crossings (enter/exit) where the path goes from outside to inside a zone or back.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tolling/charging/timed_piece.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::charging {

/// One thing the path did in one zone, in order along the path for that zone.
struct ZoneEvent {
  enum class Kind { Part, Enter, Exit };
  Kind kind = Kind::Part;
  std::uint32_t zone = 0;  // index into the zones
  /// Part: the along interval and times inside the zone. Enter/Exit: a zero-length piece at the
  /// crossing (its start_ns is the crossing's time).
  TimedPiece piece;
  bool starts_visit = false;  // Part: the first part of a visit (after an entry, or a path start inside)
  Eigen::Vector2d en_m = Eigen::Vector2d::Zero();  // Enter/Exit: the crossing point (map frame)
};

class ZoneTracker {
 public:
  /// Both must outlive the tracker.
  ZoneTracker(const map::RoadNetwork& network, const zones::PlanarZones& zones);

  /// Appends the events of the next piece of the path (zero-length pieces give none).
  void clip(const TimedPiece& piece, std::vector<ZoneEvent>& out);
  /// The path is broken (a gap, a new trip): where it resumes inside a zone is no crossing.
  void break_path();

 private:
  enum class State { Unknown, Outside, Inside };
  void cross(std::uint32_t zone, bool enter, const TimedPiece& piece, double s_m,
             std::vector<ZoneEvent>& out);

  const map::RoadNetwork& network_;
  const zones::PlanarZones& zones_;
  std::vector<State> state_;
  std::vector<zones::ZoneInterval> intervals_;  // scratch
  std::vector<bool> touched_;                   // scratch
};

}  // namespace urbantoll::charging
