// The zone file readers' common parts: JSON text with located parse errors, and the features
// read from a GeoJSON document or the Berlin LEZ ring list before ids are assigned.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tolling/zones/zone_set.hpp"

namespace urbantoll::zones::detail {

/// Parses JSON; on failure throws ZoneError "<source>:<line>:<column>: not JSON: <what>".
nlohmann::json parse_json(const std::string& text, const std::string& source_name);

/// One feature's area before ids are assigned.
struct RawFeature {
  std::string pointer;  // JSON pointer of the feature ("" for a bare geometry)
  std::string id;       // empty when the feature names no id
  std::string name;
  std::string properties_json = "{}";
  std::vector<Zone::Polygon> polygons;
};

/// GeoJSON FeatureCollection / Feature / Polygon / MultiPolygon; rings checked (ZoneError located
/// by "<source>: <JSON pointer>").
std::vector<RawFeature> read_geojson_zones(const nlohmann::json& root, const std::string& source_name);
/// The Berlin LEZ format: an array of rings, each an array of {"latitude", "longitude"} objects;
/// one feature, every ring a polygon (nesting turns inner rings into holes later).
std::vector<RawFeature> read_ring_list(const nlohmann::json& root, const std::string& source_name);
/// JSON pointer escaping of one reference token ("~" -> "~0", "/" -> "~1").
std::string pointer_token(const std::string& key);

}  // namespace urbantoll::zones::detail
