// GeoJSON exchange of the map (WGS-84 lon/lat): read building footprints with heights into the
// local frame of an origin; write a CityMap's road segments and buildings as FeatureCollections.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::map {

struct GeoJsonBuildingOptions {
  double storey_height_m = 3.0;        // building:levels / levels x storey height
  double default_height_m = 10.0;      // when a feature has no usable height property
  double min_footprint_area_m2 = 1.0;  // smaller footprints (after GEOS repair) are dropped
};

struct GeoJsonReadReport {
  std::int64_t features = 0;
  std::int64_t skipped_not_polygon = 0;  // Point, LineString, null geometry ...
  std::int64_t footprints = 0;           // Buildings produced
  std::int64_t repaired = 0;
  std::int64_t dropped_degenerate = 0;
  std::int64_t dropped_invalid = 0;
  std::int64_t inner_rings_ignored = 0;
  std::int64_t height_from_tag = 0, height_from_levels = 0, height_from_default = 0;
};

/// Buildings from GeoJSON text (a FeatureCollection, a Feature or a bare Polygon/MultiPolygon).
/// Height: property "height" or "height_m" (number or "12 m"), else "building:levels" or "levels"
/// x storey height, else the default; a "height_source" property naming a HeightSource is kept.
/// Id: property "id", else the feature's "id", when an integer; else the feature's 1-based index.
/// Throws std::runtime_error naming what is wrong (not JSON, wrong structure, bad coordinates).
std::vector<Building> parse_geojson_buildings(const std::string& text, const gnss::Geodetic& origin,
                                              const GeoJsonBuildingOptions& options = {},
                                              GeoJsonReadReport* report = nullptr);
/// Same from a file; errors name the file.
std::vector<Building> read_geojson_buildings(const std::string& path, const gnss::Geodetic& origin,
                                             const GeoJsonBuildingOptions& options = {},
                                             GeoJsonReadReport* report = nullptr);

/// One LineString per segment (from -> to), properties id, way_id, highway, oneway, width_m, lanes,
/// name, length_m, height_m (the road surface's ellipsoidal height: the origin's, OSM has none).
std::string roads_to_geojson(const CityMap& map);
/// One Polygon per building (closed ring, counter-clockwise), properties id, height_m, height_source.
std::string buildings_to_geojson(const CityMap& map);
void write_roads_geojson(const CityMap& map, const std::string& path);
void write_buildings_geojson(const CityMap& map, const std::string& path);

}  // namespace urbantoll::map
