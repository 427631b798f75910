// A trip's driven path from the route decoder: every settled fix extends the path along the decoded
// route (never backwards along one direction), timed between fixes, its evidence the certainty of
// the route there; chain breaks and long bridges are gaps across which nothing is charged.
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <vector>

#include "tolling/charging/charge_fix.hpp"
#include "tolling/charging/charging_options.hpp"
#include "tolling/charging/path_builder.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/matching/route_decoder.hpp"

namespace urbantoll::charging {

/// The pieces driven from `from` (leaving it in its direction) to `to` along the decoded route, at
/// most max_m long: none when `to` lies behind `from` in the same direction on the same segment (the
/// decoder kept the vehicle there: along-track noise), one reversed piece for a U-turn on one
/// segment. Nullopt when no route fits.
std::optional<std::vector<map::PathPiece>> route_pieces(const map::RoadNetwork& network,
                                                        const matching::RouteState& from,
                                                        const matching::RouteState& to, double max_m);

class DecodedPath {
 public:
  /// The network and frame must outlive the path; the options must be valid (std::invalid_argument).
  DecodedPath(const map::RoadNetwork& network, const map::LocalFrame& frame, const ChargingOptions& options);

  /// The next fix, strictly later than the previous one (the caller checks). Appends the steps the
  /// fixes settled by it give. True when the fix takes part (a position with a road near it).
  bool add(const ChargeFix& fix, std::vector<PathStep>& out);
  /// Settles every held fix (the trip's end).
  void finish(std::vector<PathStep>& out);
  /// Forgets the trip: nothing held, the next fix starts afresh.
  void reset();
  /// Fixes held by the decoder, not yet part of the path (the bill's latency in epochs).
  std::size_t held() const { return decoder_.held(); }
  const matching::RouteDecoderSummary& summary() const { return decoder_.summary(); }

 private:
  struct Pending {
    std::uint64_t tag = 0;  // the decoder's tag of the fix
    ChargeFix fix;
    int skipped = 0;  // fixes without a road position just before it
  };
  void on_settled(const matching::SettledFix& s, std::vector<PathStep>& out);
  void anchor(const matching::SettledFix& s, const ChargeFix& fix);
  void remember(const matching::SettledFix& s, const ChargeFix& fix);
  PathGap gap(const ChargeFix& fix, const matching::RouteState& to, const char* reason, int skipped,
              double network_m) const;

  const map::RoadNetwork& network_;
  const map::LocalFrame& frame_;
  ChargingOptions options_;
  matching::RouteDecoder decoder_;
  std::deque<Pending> pending_;
  std::vector<matching::SettledFix> settled_;  // scratch
  std::uint64_t next_tag_ = 0;
  int skipped_ = 0;  // fixes without a road position since the last one given to the decoder
  bool anchored_ = false;
  matching::RouteState end_;  // where the charged path ends
  ChargeFix last_;            // the last settled fix
  double last_margin_ = 0.0;
  bool last_has_rival_ = false;
  matching::RouteState last_rival_;
  std::uint64_t steps_ = 0;
};

}  // namespace urbantoll::charging
