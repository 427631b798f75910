// A vehicle's driven path from its fixes: between consecutive matched fixes the network path (the
// along interval on one segment, else RoadNetwork::route_path), timed by linear interpolation with
// distance; short gaps without matched fixes bridged along the network, long or implausible ones
// flagged as gaps across which nothing is charged.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tolling/charging/charge_fix.hpp"
#include "tolling/charging/charge_record.hpp"
#include "tolling/charging/charging_options.hpp"
#include "tolling/charging/timed_piece.hpp"
#include "tolling/map/road_network.hpp"

namespace urbantoll::charging {

/// A stretch of time across which the path is unknown: nothing is charged across it.
struct PathGap {
  std::int64_t start_ns = 0, end_ns = 0;  // GPS ns of the matched fixes on either side
  std::string reason;     // "too_long" (> bridge_max_s), "too_far" (bridged path > bridge_max_m),
                          // "implausible_speed" (no path within max_speed_mps x dt + route_slack_m)
  int skipped_fixes = 0;  // fixes without a matched position inside it
  std::string from_segment, to_segment;
  double network_m = -1.0;  // shortest network distance when known (too_far), else -1
};

/// What adding one fix gave.
struct PathStep {
  std::vector<TimedPiece> pieces;  // in driving order; empty when standing or not yet anchored
  std::optional<PathGap> gap;
  bool used = false;  // the fix was matched and became the path's current end
};

class PathBuilder {
 public:
  /// The network must outlive the builder; the options must be valid (std::invalid_argument).
  PathBuilder(const map::RoadNetwork& network, const ChargingOptions& options);

  /// The next fix of the vehicle, strictly later than the previous one (the caller checks).
  PathStep add(const ChargeFix& fix);
  /// Forgets the path's end (a new trip): the next matched fix starts afresh.
  void reset();
  /// Hops taken as noise so far (ChargingOptions::detour_max_hop_m): re-anchored, not charged.
  std::uint64_t detours() const { return detours_; }

 private:
  PathStep join(const ChargeFix& fix, double dt_s);
  PathGap gap(const ChargeFix& fix, const char* reason, double network_m) const;
  void anchor(const ChargeFix& fix);
  /// Whether the piece runs against the vehicle's velocity at that fix (ChargingOptions::reverse_speed_mps).
  bool against_travel(const map::PathPiece& piece, const ChargeFix& at) const;

  const map::RoadNetwork& network_;
  ChargingOptions options_;
  bool anchored_ = false;
  gnss::RoadPosition position_;  // where the charged path ends (moves on past the deadband only)
  ChargeFix last_;               // the last matched fix (times, evidence)
  int skipped_ = 0;              // fixes without a matched position since last_
  std::uint64_t steps_ = 0;
  std::uint64_t detours_ = 0;
};

}  // namespace urbantoll::charging
