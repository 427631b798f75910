// GeoJSON exchange of the map with nlohmann-json: buildings in (WGS-84 -> local ENU, GEOS-cleaned),
// roads and buildings out (local ENU -> WGS-84).
#include "tolling/map/geojson.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "tolling/map/footprint.hpp"
#include "tolling/map/height_source.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/tag_values.hpp"

namespace urbantoll::map {

namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

class BuildingReader {
 public:
  BuildingReader(const gnss::Geodetic& origin, const GeoJsonBuildingOptions& options,
                 GeoJsonReadReport& report)
      : frame_(origin), options_(options), report_(report), cleaner_(options.min_footprint_area_m2) {}

  void read_root(const json& root) {
    if (!root.is_object()) throw std::runtime_error("top level is not a JSON object");
    const std::string type = string_member(root, "type", "top level");
    if (type == "FeatureCollection") {
      const auto it = root.find("features");
      if (it == root.end() || !it->is_array())
        throw std::runtime_error("FeatureCollection without a 'features' array");
      for (std::size_t i = 0; i < it->size(); ++i) feature((*it)[i], i);
    } else if (type == "Feature") {
      feature(root, 0);
    } else if (type == "Polygon" || type == "MultiPolygon") {
      ++report_.features;
      geometry(root, json::object(), 1, "geometry");
    } else {
      throw std::runtime_error("top-level type '" + type +
                               "' is not FeatureCollection, Feature or (Multi)Polygon");
    }
  }

  std::vector<Building>& buildings() { return buildings_; }

 private:
  static std::string string_member(const json& j, const char* key, const std::string& where) {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string()) {
      throw std::runtime_error(where + ": missing or non-string '" + key + "'");
    }
    return it->get<std::string>();
  }

  void feature(const json& f, std::size_t index) {
    const std::string where = "feature " + std::to_string(index);
    if (!f.is_object()) throw std::runtime_error(where + " is not an object");
    if (string_member(f, "type", where) != "Feature")
      throw std::runtime_error(where + ": type is not 'Feature'");
    ++report_.features;
    const auto g = f.find("geometry");
    if (g == f.end()) throw std::runtime_error(where + ": no 'geometry' member");
    const auto p = f.find("properties");
    const json props = (p != f.end() && p->is_object()) ? *p : json::object();
    std::int64_t id = static_cast<std::int64_t>(index) + 1;
    if (const auto pid = props.find("id"); pid != props.end() && pid->is_number_integer()) {
      id = pid->get<std::int64_t>();
    } else if (const auto fid = f.find("id"); fid != f.end() && fid->is_number_integer()) {
      id = fid->get<std::int64_t>();
    }
    if (g->is_null()) {
      ++report_.skipped_not_polygon;
      return;
    }
    if (!g->is_object()) throw std::runtime_error(where + ": 'geometry' is not an object");
    geometry(*g, props, id, where);
  }

  void geometry(const json& g, const json& props, std::int64_t id, const std::string& where) {
    const std::string type = string_member(g, "type", where + " geometry");
    const auto c = g.find("coordinates");
    if (type != "Polygon" && type != "MultiPolygon") {
      ++report_.skipped_not_polygon;
      return;
    }
    if (c == g.end() || !c->is_array())
      throw std::runtime_error(where + ": " + type + " without a coordinates array");
    Building proto;
    proto.id = id;
    set_height(props, proto, where);
    if (type == "Polygon") {
      polygon(*c, proto, where);
    } else {
      for (std::size_t i = 0; i < c->size(); ++i)
        polygon((*c)[i], proto, where + " polygon " + std::to_string(i));
    }
  }

  void polygon(const json& rings, const Building& proto, const std::string& where) {
    if (!rings.is_array() || rings.empty())
      throw std::runtime_error(where + ": a polygon needs at least one ring");
    report_.inner_rings_ignored += static_cast<std::int64_t>(rings.size()) - 1;
    const json& outer = rings[0];
    if (!outer.is_array() || outer.size() < 4) {
      throw std::runtime_error(where + ": outer ring needs at least 4 positions");
    }
    std::vector<Eigen::Vector2d> ring;
    ring.reserve(outer.size());
    for (std::size_t i = 0; i < outer.size(); ++i) {
      const json& pos = outer[i];
      if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number()) {
        throw std::runtime_error(where + ": position " + std::to_string(i) + " is not [lon, lat]");
      }
      const double lon = pos[0].get<double>(), lat = pos[1].get<double>();
      if (!(std::abs(lon) <= 180.0) || !(std::abs(lat) <= 90.0)) {
        throw std::runtime_error(where + ": position " + std::to_string(i) + " is outside lon/lat range");
      }
      ring.push_back(frame_.to_en(lat * kDegToRad, lon * kDegToRad));
    }
    auto cleaned = cleaner_.clean(ring);
    switch (cleaned.status) {
      case FootprintStatus::Degenerate:
        ++report_.dropped_degenerate;
        return;
      case FootprintStatus::Invalid:
        ++report_.dropped_invalid;
        return;
      case FootprintStatus::Repaired:
        ++report_.repaired;
        break;
      case FootprintStatus::Ok:
        break;
    }
    for (auto& poly : cleaned.polygons) {
      switch (proto.height_source) {
        case HeightSource::BuildingLevels:
          ++report_.height_from_levels;
          break;
        case HeightSource::CityDefault:
          ++report_.height_from_default;
          break;
        default:
          ++report_.height_from_tag;
          break;
      }
      Building b = proto;
      b.footprint_en_m = std::move(poly);
      buildings_.push_back(std::move(b));
      ++report_.footprints;
    }
  }

  static std::optional<double> number_or_text(const json& props, const char* key, bool levels) {
    const auto it = props.find(key);
    if (it == props.end() || it->is_null()) return std::nullopt;
    if (it->is_number()) {
      const double v = it->get<double>();
      if (std::isfinite(v) && v > 0.0) return v;
      return std::nullopt;
    }
    if (it->is_string()) {
      const auto v = levels ? parse_levels(it->get<std::string>()) : parse_metres(it->get<std::string>());
      if (v && *v > 0.0) return v;
    }
    return std::nullopt;
  }

  void set_height(const json& props, Building& b, const std::string& where) const {
    auto h = number_or_text(props, "height", false);
    if (!h) h = number_or_text(props, "height_m", false);
    auto levels = number_or_text(props, "building:levels", true);
    if (!levels) levels = number_or_text(props, "levels", true);
    if (h) {
      b.height_m = *h;
      b.height_source = HeightSource::TagHeight;
    } else if (levels) {
      b.height_m = *levels * options_.storey_height_m;
      b.height_source = HeightSource::BuildingLevels;
    } else {
      b.height_m = options_.default_height_m;
      b.height_source = HeightSource::CityDefault;
    }
    if (const auto s = props.find("height_source"); s != props.end() && s->is_string()) {
      const auto source = height_source_from_string(s->get<std::string>());
      if (!source)
        throw std::runtime_error(where + ": unknown height_source '" + s->get<std::string>() + "'");
      b.height_source = *source;
    }
  }

  LocalFrame frame_;
  const GeoJsonBuildingOptions& options_;
  GeoJsonReadReport& report_;
  FootprintCleaner cleaner_;
  std::vector<Building> buildings_;
};

json lon_lat(const LocalFrame& frame, const Eigen::Vector2d& en) {
  const gnss::Geodetic g = frame.to_geodetic(en);
  return json::array({g.lon_rad * kRadToDeg, g.lat_rad * kRadToDeg});
}

json collection(const CityMap& map, json features) {
  return json{{"type", "FeatureCollection"},
              {"urbantoll_origin",
               {{"lat_deg", map.origin.lat_rad * kRadToDeg},
                {"lon_deg", map.origin.lon_rad * kRadToDeg},
                {"height_m", map.origin.height_m}}},
              {"features", std::move(features)}};
}

void write_text(const std::string& text, const std::string& path) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("GeoJSON: cannot write '" + path + "'");
  out << text << '\n';
  if (!out) throw std::runtime_error("GeoJSON: write to '" + path + "' failed");
}

}  // namespace

std::vector<Building> parse_geojson_buildings(const std::string& text, const gnss::Geodetic& origin,
                                              const GeoJsonBuildingOptions& options,
                                              GeoJsonReadReport* report) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(std::string("GeoJSON: not valid JSON: ") + e.what());
  }
  GeoJsonReadReport local;
  BuildingReader reader(origin, options, local);
  try {
    reader.read_root(root);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("GeoJSON: ") + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("GeoJSON: ") + e.what());
  }
  if (report != nullptr) *report = local;
  return std::move(reader.buildings());
}

std::vector<Building> read_geojson_buildings(const std::string& path, const gnss::Geodetic& origin,
                                             const GeoJsonBuildingOptions& options,
                                             GeoJsonReadReport* report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("GeoJSON: cannot open '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_geojson_buildings(text.str(), origin, options, report);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("'" + path + "': " + e.what());
  }
}

std::string roads_to_geojson(const CityMap& map) {
  const LocalFrame frame(map.origin);
  json features = json::array();
  for (const auto& s : map.segments) {
    json coords = json::array(
        {lon_lat(frame, map.nodes.at(s.from_node).en_m), lon_lat(frame, map.nodes.at(s.to_node).en_m)});
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", std::move(coords)}}},
                        {"properties",
                         {{"id", s.id},
                          {"way_id", s.way_id},
                          {"highway", s.highway},
                          {"oneway", s.oneway},
                          {"width_m", s.width_m},
                          {"lanes", s.lanes},
                          {"name", s.name},
                          {"length_m", s.length_m},
                          {"height_m", map.origin.height_m}}}});
  }
  return collection(map, std::move(features)).dump();
}

std::string buildings_to_geojson(const CityMap& map) {
  const LocalFrame frame(map.origin);
  json features = json::array();
  for (const auto& b : map.buildings) {
    json ring = json::array();
    for (const auto& p : b.footprint_en_m) ring.push_back(lon_lat(frame, p));
    if (!b.footprint_en_m.empty()) ring.push_back(lon_lat(frame, b.footprint_en_m.front()));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "Polygon"}, {"coordinates", json::array({std::move(ring)})}}},
                        {"properties",
                         {{"id", b.id},
                          {"height_m", b.height_m},
                          {"height_source", std::string(to_string(b.height_source))}}}});
  }
  return collection(map, std::move(features)).dump();
}

void write_roads_geojson(const CityMap& map, const std::string& path) {
  write_text(roads_to_geojson(map), path);
}
void write_buildings_geojson(const CityMap& map, const std::string& path) {
  write_text(buildings_to_geojson(map), path);
}

}  // namespace urbantoll::map
