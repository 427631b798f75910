// Exempt roads (GeoJSON LineStrings with ids, e.g. the Paris ZFE "voies spéciales") and the map
// segments lying along them, found by distance in the map's local frame.
#include "tolling/zones/exempt_roads.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "tolling/map/local_frame.hpp"
#include "tolling/zones/zone_set.hpp"
#include "zone_readers.hpp"

namespace urbantoll::zones {

namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;

[[noreturn]] void fail(const std::string& source, const std::string& pointer, const std::string& what) {
  throw ZoneError(source + ": " + pointer + ": " + what);
}

std::vector<Eigen::Vector2d> line(const json& points, const std::string& source, const std::string& pointer) {
  if (!points.is_array() || points.size() < 2)
    fail(source, pointer, "a line needs an array of >= 2 positions");
  std::vector<Eigen::Vector2d> out;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const json& pos = points[i];
    const std::string at = pointer + "/" + std::to_string(i);
    if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number()) {
      fail(source, at, "position is not [lon, lat]");
    }
    const Eigen::Vector2d p(pos[0].get<double>(), pos[1].get<double>());
    if (!(std::abs(p.x()) <= 180.0) || !(std::abs(p.y()) <= 90.0)) fail(source, at, "lon/lat out of range");
    out.push_back(p);
  }
  return out;
}

void feature(const json& f, std::size_t index, const std::string& source, std::vector<ExemptRoad>& out) {
  const std::string pointer = "/features/" + std::to_string(index);
  if (!f.is_object()) fail(source, pointer, "feature is not an object");
  ExemptRoad road;
  road.id = "road-" + std::to_string(index);
  const auto props = f.find("properties");
  if (props != f.end() && props->is_object()) {
    road.properties_json = props->dump();
    if (const auto id = props->find("id"); id != props->end() && id->is_string())
      road.id = id->get<std::string>();
  } else if (const auto id = f.find("id"); id != f.end() && id->is_string()) {
    road.id = id->get<std::string>();
  }
  const auto geom = f.find("geometry");
  if (geom == f.end() || !geom->is_object()) fail(source, pointer + "/geometry", "missing or not an object");
  const auto type = geom->find("type");
  const auto coords = geom->find("coordinates");
  if (type == geom->end() || !type->is_string())
    fail(source, pointer + "/geometry/type", "missing or not a string");
  if (coords == geom->end()) fail(source, pointer + "/geometry/coordinates", "missing");
  const std::string at = pointer + "/geometry/coordinates";
  if (*type == "LineString") {
    road.line_lonlat_deg = line(*coords, source, at);
    out.push_back(std::move(road));
  } else if (*type == "MultiLineString" && coords->is_array()) {
    for (std::size_t k = 0; k < coords->size(); ++k) {
      ExemptRoad part = road;
      part.id += "#" + std::to_string(k);
      part.line_lonlat_deg = line((*coords)[k], source, at + "/" + std::to_string(k));
      out.push_back(std::move(part));
    }
  } else {
    fail(source, pointer + "/geometry/type",
         "'" + type->get<std::string>() + "' is not LineString or MultiLineString");
  }
}

double distance_to_line(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Eigen::Vector2d d = line[i + 1] - line[i];
    const double t =
        d.squaredNorm() > 0.0 ? std::clamp((p - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (line[i] + t * d - p).norm());
  }
  return best;
}

}  // namespace

std::vector<ExemptRoad> parse_exempt_roads(const std::string& text, const std::string& source_name) {
  const json root = detail::parse_json(text, source_name);
  std::vector<ExemptRoad> out;
  if (!root.is_object() || root.value("type", "") != "FeatureCollection") {
    fail(source_name, "/", "not a GeoJSON FeatureCollection");
  }
  const auto features = root.find("features");
  if (features == root.end() || !features->is_array())
    fail(source_name, "/features", "missing or not an array");
  for (std::size_t i = 0; i < features->size(); ++i) feature((*features)[i], i, source_name, out);
  return out;
}

std::vector<ExemptRoad> load_exempt_roads(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ZoneError(path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse_exempt_roads(buffer.str(), path);
}

std::vector<std::string> segments_along(const map::CityMap& map, const std::vector<ExemptRoad>& roads,
                                        double max_offset_m) {
  const map::LocalFrame frame(map.origin);
  std::vector<std::vector<Eigen::Vector2d>> lines;
  for (const auto& road : roads) {
    std::vector<Eigen::Vector2d> en;
    for (const auto& p : road.line_lonlat_deg)
      en.push_back(frame.to_en(p.y() * kDegToRad, p.x() * kDegToRad));
    lines.push_back(std::move(en));
  }
  std::vector<std::string> ids;
  for (const auto& s : map.segments) {
    const Eigen::Vector2d a = map.nodes[s.from_node].en_m, b = map.nodes[s.to_node].en_m;
    for (const auto& l : lines) {
      if (distance_to_line(a, l) <= max_offset_m && distance_to_line(b, l) <= max_offset_m &&
          distance_to_line(0.5 * (a + b), l) <= max_offset_m) {
        ids.push_back(s.id);
        break;
      }
    }
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  return ids;
}

}  // namespace urbantoll::zones
