// Where zones and roads lie (lon/lat boxes in degrees) and which zones a road map reaches: a zones
// file for another city, or a zone no road enters, can never be charged.
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "tolling/map/city_map.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::zones {

/// A longitude/latitude box in degrees (no antimeridian handling); empty until a point is added.
struct LonLatBox {
  double west_deg = std::numeric_limits<double>::infinity();
  double south_deg = std::numeric_limits<double>::infinity();
  double east_deg = -std::numeric_limits<double>::infinity();
  double north_deg = -std::numeric_limits<double>::infinity();

  bool empty() const { return !(west_deg <= east_deg && south_deg <= north_deg); }
  void add(double lon_deg, double lat_deg);
  /// Grows to cover `other` too (an empty one adds nothing).
  void add(const LonLatBox& other);
  /// Closed boxes: touching counts. False when either is empty.
  bool intersects(const LonLatBox& other) const;
  /// "lon -0.1553..-0.0731, lat 51.4981..51.5287" (4 decimals, about 10 m), or "empty".
  std::string to_string() const;
};

/// The box of a zone's rings, of every zone of a set.
LonLatBox lon_lat_box(const Zone& zone);
LonLatBox lon_lat_box(const ZoneSet& zones);
/// The box of the map's road segments' end nodes (from its local frame); empty without segments.
LonLatBox road_box(const map::CityMap& map);

/// How a zone set and a road map meet.
struct RoadCoverage {
  LonLatBox zones_box, roads_box;
  std::vector<bool> reached;  // per zone (index as in ZoneSet::zones()): a road segment runs inside it
  std::size_t reached_count() const;
};

/// Which zones the map's road segments enter: a segment with a stretch inside the zone or along its
/// boundary (what the charging's clip finds; touching at one point is no stretch). `planar` is the
/// set in the map's frame, `zones.in_frame(LocalFrame(map.origin))` (a ChargingContext's zones). A
/// zone whose lon/lat box does not meet the roads' box is not reached without projecting it (a zone
/// on the far side of the Earth could fall on the map's tangent plane). Stops at the first segment
/// inside each zone; else one clip per segment (a box test for segments far from every zone).
RoadCoverage road_coverage(const ZoneSet& zones, const PlanarZones& planar, const map::CityMap& map);

}  // namespace urbantoll::zones
