// The trip report: one self-contained HTML page (inline SVG and CSS, no network) showing a trip's
// roads, zone boundaries, fixes by evidence, matched path and crossings, its charges and its chain.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "audit/audit_queries.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::audit {

struct TripReportOptions {
  /// Roads within this distance of the trip's extent are drawn [m]: a block or two around it.
  double roads_margin_m = 150.0;
  /// At most this many road segments drawn (a whole city's map given by mistake stays a few MB).
  std::size_t max_road_segments = 20000;
  int width_px = 1000;  // the map's SVG size
  int height_px = 700;
  std::string validate() const;
};

/// What the report draws besides the trip: both optional.
struct TripReportInputs {
  const map::RoadNetwork* roads = nullptr;  // the segments near the trip and the matched path's geometry
  std::vector<zones::Zone> zones;           // boundaries drawn (lon/lat rings)
};

/// The page, UTF-8. Every text from the store (vehicle, zone, band, ...) is HTML-escaped. Without
/// roads the matched path is drawn through the fixes matched to a road segment. SVG ids and classes
/// (docs/audit.md): #zone-boundary (path.zone per zone), #matched-path, #roads (line.road),
/// #fixes (circle.fix.ev-<evidence>), #crossings (circle.crossing), table#charges, #chain-verdict.
std::string render_trip_report(const TripExplanation& trip, const TripReportInputs& inputs,
                               const TripReportOptions& options = {});

/// `text` safe inside HTML text and quoted attribute values (& < > " ' escaped).
std::string html_escape(const std::string& text);

}  // namespace urbantoll::audit
