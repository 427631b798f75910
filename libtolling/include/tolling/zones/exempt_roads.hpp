// Exempt roads of a zone scheme (e.g. the Paris ZFE "voies spéciales"): GeoJSON LineStrings with
// ids, and the map segments lying along them (so that a tariff can exempt those segment ids).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::zones {

/// One exempt road: an id, its properties, its polyline (lon/lat degrees, GeoJSON order).
struct ExemptRoad {
  std::string id;  // property "id", else the feature's "id", else "road-<feature index>"
  std::string properties_json;
  std::vector<Eigen::Vector2d> line_lonlat_deg;
};

/// Reads LineString / MultiLineString features (a MultiLineString gives one road per part, ids
/// "<id>#<k>"). Other geometries are errors. Throws ZoneError with the location.
std::vector<ExemptRoad> load_exempt_roads(const std::string& path);
std::vector<ExemptRoad> parse_exempt_roads(const std::string& text, const std::string& source_name);

/// Ids of the map's segments lying along an exempt road: both ends and the middle of the segment
/// within `max_offset_m` of the road's polyline (in the map's frame). Sorted, unique.
std::vector<std::string> segments_along(const map::CityMap& map, const std::vector<ExemptRoad>& roads,
                                        double max_offset_m);

}  // namespace urbantoll::zones
