// Roads from GeoJSON (as `urbantoll sim` writes roads.geojson, map::roads_to_geojson): LineStrings
// back into a CityMap's segments and shared nodes; load_roads picks the reader by file name.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::map {

/// What read_geojson_roads read.
struct GeoJsonRoadReport {
  std::int64_t features = 0;
  std::int64_t segments = 0;
  std::int64_t nodes = 0;
  std::int64_t junctions = 0;        // nodes touched by 3 or more segment ends
  std::int64_t length_mismatch = 0;  // length_m property off the coordinates' length by > 1 cm
  /// Road surface height (ellipsoidal, m) per segment from the feature's `height_m` property, NaN
  /// where it has none (RoadNetwork::set_segment_heights takes this table).
  std::vector<double> height_m;
};

/// Roads from GeoJSON text: a FeatureCollection of LineString features (WGS-84 lon/lat degrees).
/// Properties: id (string or integer, required, unique), way_id, highway, oneway (bool, 0/1 or
/// "yes"/"no"), width_m (> 0; else lanes x 3.25 m), lanes (>= 1, default 1), name, length_m (only
/// checked against the coordinates, counted in the report), height_m (the road surface height).
/// A LineString of n > 2 positions gives n - 1 segments "<id>:<k>". Ends within 1 cm of each other
/// are one node. Origin: `origin` if given, else the file's `urbantoll_origin` member, else the
/// first position at the first height_m (0 without). Throws std::runtime_error naming the feature
/// and what is wrong (not JSON, not a FeatureCollection, a geometry that is not a LineString,
/// fewer than 2 positions, a position that is not finite [lon, lat] in range, no id, an id twice,
/// a property of the wrong type).
CityMap parse_geojson_roads(const std::string& text,
                            const std::optional<gnss::Geodetic>& origin = std::nullopt,
                            GeoJsonRoadReport* report = nullptr);
/// Same from a file; errors name the file.
CityMap read_geojson_roads(const std::string& path,
                           const std::optional<gnss::Geodetic>& origin = std::nullopt,
                           GeoJsonRoadReport* report = nullptr);

/// Roads only, by the file's name: .osm, .pbf, .osm.bz2, .osm.gz -> load_osm (buildings not
/// imported; origin as OsmImportOptions::origin), .geojson, .json -> read_geojson_roads.
/// `height_m`, when given, receives the per-segment road heights (NaN for none; all NaN for OSM).
/// Throws std::runtime_error naming the file for any other name and for unreadable input.
CityMap load_roads(const std::string& path, const std::optional<gnss::Geodetic>& origin = std::nullopt,
                   std::vector<double>* height_m = nullptr);

}  // namespace urbantoll::map
