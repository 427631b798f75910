// Roads from GeoJSON with nlohmann-json: LineStrings (WGS-84 -> local ENU) into segments, their ends
// merged into nodes on a 1 cm grid; load_roads dispatches between this and the OSM import.
#include "tolling/map/roads_geojson.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/topology.hpp"

namespace urbantoll::map {

namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Ends this close are one node: our own files repeat a node's coordinates exactly (17 digits), and
// distinct OSM nodes of a road lie metres apart; 1 cm absorbs rounding by other writers.
constexpr double kNodeMergeM = 0.01;
constexpr double kLengthToleranceM = 0.01;  // length_m property vs the coordinates (report only)
constexpr double kLaneWidthM = 3.25;        // width without width_m: lanes x this (as the OSM import)
const double kNoHeight = std::numeric_limits<double>::quiet_NaN();

class Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One feature's line and its properties, before the nodes are known.
struct Line {
  std::vector<Eigen::Vector2d> lon_lat_deg;
  RoadSegment proto;
  double height_m = kNoHeight;
  std::optional<double> length_m;
  std::string where;
};

std::optional<std::int64_t> leading_integer(const std::string& s) {
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end == s.data()) return std::nullopt;
  return v;
}

class RoadReader {
 public:
  explicit RoadReader(GeoJsonRoadReport& report) : report_(report) {}

  std::vector<Line> read(const json& root) {
    if (!root.is_object()) throw Failure("top level is not a JSON object");
    const auto type = root.find("type");
    if (type == root.end() || !type->is_string() || type->get<std::string>() != "FeatureCollection")
      throw Failure("top level is not a FeatureCollection");
    const auto features = root.find("features");
    if (features == root.end() || !features->is_array())
      throw Failure("FeatureCollection without a 'features' array");
    std::vector<Line> lines;
    for (std::size_t i = 0; i < features->size(); ++i) lines.push_back(feature((*features)[i], i));
    return lines;
  }

 private:
  [[noreturn]] static void fail(const std::string& where, const std::string& what) {
    throw Failure(where + ": " + what);
  }

  Line feature(const json& f, std::size_t index) {
    Line line;
    line.where = "feature " + std::to_string(index);
    if (!f.is_object()) fail(line.where, "not an object");
    ++report_.features;
    const auto p = f.find("properties");
    if (p == f.end() || !p->is_object()) fail(line.where, "no 'properties' object");
    read_id(*p, line);
    read_properties(*p, line);
    const auto g = f.find("geometry");
    if (g == f.end() || !g->is_object()) fail(line.where, "no 'geometry' object");
    const auto gt = g->find("type");
    if (gt == g->end() || !gt->is_string() || gt->get<std::string>() != "LineString") {
      const std::string found = gt == g->end() ? std::string("no type") : gt->dump();
      fail(line.where, std::string("geometry is not a LineString (").append(found).append(")"));
    }
    const auto c = g->find("coordinates");
    if (c == g->end() || !c->is_array() || c->size() < 2)
      fail(line.where, "a LineString needs a coordinates array of at least 2 positions");
    for (std::size_t k = 0; k < c->size(); ++k) line.lon_lat_deg.push_back(position((*c)[k], line.where, k));
    return line;
  }

  void read_id(const json& props, Line& line) {
    const auto id = props.find("id");
    if (id == props.end() || id->is_null()) fail(line.where, "no 'id' property");
    if (id->is_string()) {
      line.proto.id = id->get<std::string>();
    } else if (id->is_number_integer()) {
      line.proto.id = std::to_string(id->get<std::int64_t>());
    } else {
      fail(line.where, "'id' is neither a string nor an integer");
    }
    if (line.proto.id.empty()) fail(line.where, "empty 'id'");
    line.where += " (id '" + line.proto.id + "')";
  }

  static const json* member(const json& props, const char* key) {
    const auto it = props.find(key);
    return (it == props.end() || it->is_null()) ? nullptr : &*it;
  }

  static double number(const json& v, const char* key, const std::string& where) {
    if (!v.is_number()) fail(where, std::string("'") + key + "' is not a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(where, std::string("'") + key + "' is not finite");
    return x;
  }

  static bool oneway(const json& v, const std::string& where) {
    if (v.is_boolean()) return v.get<bool>();
    if (v.is_number_integer() && (v.get<std::int64_t>() == 0 || v.get<std::int64_t>() == 1))
      return v.get<std::int64_t>() == 1;
    if (v.is_string()) {
      const std::string s = v.get<std::string>();
      if (s == "yes" || s == "true" || s == "1") return true;
      if (s == "no" || s == "false" || s == "0") return false;
    }
    fail(where, "'oneway' is not a boolean, 0/1 or yes/no (" + v.dump() + ")");
  }

  static std::string text(const json& v, const char* key, const std::string& where) {
    if (!v.is_string()) fail(where, std::string("'") + key + "' is not a string");
    return v.get<std::string>();
  }

  void read_properties(const json& props, Line& line) {
    RoadSegment& s = line.proto;
    const std::string& where = line.where;
    s.way_id = leading_integer(s.id).value_or(0);
    if (const json* v = member(props, "way_id")) {
      if (!v->is_number_integer()) fail(where, "'way_id' is not an integer");
      s.way_id = v->get<std::int64_t>();
    }
    if (const auto colon = s.id.rfind(':'); colon != std::string::npos)
      s.index_in_way = static_cast<int>(leading_integer(s.id.substr(colon + 1)).value_or(0));
    if (const json* v = member(props, "highway")) s.highway = text(*v, "highway", where);
    if (const json* v = member(props, "name")) s.name = text(*v, "name", where);
    if (const json* v = member(props, "oneway")) s.oneway = oneway(*v, where);
    if (const json* v = member(props, "lanes")) {
      if (!v->is_number_integer() || v->get<std::int64_t>() < 1 || v->get<std::int64_t>() > 100)
        fail(where, "'lanes' is not an integer from 1 to 100");
      s.lanes = static_cast<int>(v->get<std::int64_t>());
    }
    if (const json* v = member(props, "width_m")) {
      s.width_m = number(*v, "width_m", where);
      if (s.width_m < 0.0) fail(where, "'width_m' is negative");
    }
    if (!(s.width_m > 0.0)) s.width_m = s.lanes * kLaneWidthM;
    if (const json* v = member(props, "length_m")) line.length_m = number(*v, "length_m", where);
    if (const json* v = member(props, "height_m")) line.height_m = number(*v, "height_m", where);
  }

  static Eigen::Vector2d position(const json& pos, const std::string& where, std::size_t k) {
    const std::string at = where + ": position " + std::to_string(k);
    if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number())
      throw Failure(at + " is not [lon, lat]");
    const double lon = pos[0].get<double>(), lat = pos[1].get<double>();
    if (!std::isfinite(lon) || !std::isfinite(lat)) throw Failure(at + " is not finite");
    if (!(std::abs(lon) <= 180.0) || !(std::abs(lat) <= 90.0))
      throw Failure(at + " is outside the lon/lat range");
    return {lon, lat};
  }

  GeoJsonRoadReport& report_;
};

std::optional<gnss::Geodetic> file_origin(const json& root) {
  const auto o = root.find("urbantoll_origin");
  if (o == root.end() || !o->is_object()) return std::nullopt;
  const auto lat = o->find("lat_deg"), lon = o->find("lon_deg"), h = o->find("height_m");
  if (lat == o->end() || lon == o->end() || !lat->is_number() || !lon->is_number())
    throw Failure("urbantoll_origin needs numbers lat_deg and lon_deg");
  gnss::Geodetic g{lat->get<double>() * kDegToRad, lon->get<double>() * kDegToRad, 0.0};
  if (h != o->end() && h->is_number()) g.height_m = h->get<double>();
  if (!std::isfinite(g.lat_rad) || !std::isfinite(g.lon_rad) || !std::isfinite(g.height_m))
    throw Failure("urbantoll_origin is not finite");
  return g;
}

/// Nodes found by position: a hash of 1 cm cells, each end looked up in its cell's neighbours.
class NodeMerger {
 public:
  explicit NodeMerger(CityMap& map) : map_(map) {}

  std::uint32_t node_at(const Eigen::Vector2d& en) {
    const auto cx = static_cast<std::int64_t>(std::floor(en.x() / kNodeMergeM));
    const auto cy = static_cast<std::int64_t>(std::floor(en.y() / kNodeMergeM));
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const auto it = cells_.find({cx + dx, cy + dy});
        if (it == cells_.end()) continue;
        for (const std::uint32_t n : it->second)
          if ((map_.nodes[n].en_m - en).norm() <= kNodeMergeM) return n;
      }
    }
    const auto n = static_cast<std::uint32_t>(map_.nodes.size());
    map_.nodes.push_back({0, en});
    cells_[{cx, cy}].push_back(n);
    return n;
  }

 private:
  CityMap& map_;
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::uint32_t>> cells_;
};

CityMap build_map(std::vector<Line>& lines, const gnss::Geodetic& origin, GeoJsonRoadReport& report) {
  CityMap map;
  map.origin = origin;
  const LocalFrame frame(origin);
  NodeMerger nodes(map);
  std::unordered_set<std::string> ids;
  for (Line& line : lines) {
    std::vector<std::uint32_t> at;
    for (const auto& ll : line.lon_lat_deg)
      at.push_back(nodes.node_at(frame.to_en(ll.y() * kDegToRad, ll.x() * kDegToRad)));
    double length_m = 0.0;
    for (std::size_t k = 0; k + 1 < at.size(); ++k) {
      RoadSegment s = line.proto;
      if (at.size() > 2) {
        s.id.append(":").append(std::to_string(k));
        s.index_in_way = static_cast<int>(k);
      }
      if (!ids.insert(s.id).second) throw Failure(line.where + ": segment id '" + s.id + "' given twice");
      s.from_node = at[k];
      s.to_node = at[k + 1];
      s.length_m = (map.nodes[s.to_node].en_m - map.nodes[s.from_node].en_m).norm();
      length_m += s.length_m;
      map.segments.push_back(std::move(s));
      report.height_m.push_back(line.height_m);
    }
    if (line.length_m && std::abs(*line.length_m - length_m) > kLengthToleranceM) ++report.length_mismatch;
  }
  build_segments_at_node(map);
  report.segments = static_cast<std::int64_t>(map.segments.size());
  report.nodes = static_cast<std::int64_t>(map.nodes.size());
  for (const auto& list : map.segments_at_node)
    if (list.size() >= 3) ++report.junctions;
  return map;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

CityMap parse_geojson_roads(const std::string& text, const std::optional<gnss::Geodetic>& origin,
                            GeoJsonRoadReport* report) {
  GeoJsonRoadReport local;
  try {
    json root;
    try {
      root = json::parse(text);
    } catch (const json::exception& e) {  // parse_error, or out_of_range for a number overflow
      throw Failure(std::string("not valid JSON: ") + e.what());
    }
    RoadReader reader(local);
    std::vector<Line> lines = reader.read(root);
    std::optional<gnss::Geodetic> o = origin ? origin : file_origin(root);
    if (!o && !lines.empty()) {
      const Line& first = lines.front();
      o = gnss::Geodetic{first.lon_lat_deg[0].y() * kDegToRad, first.lon_lat_deg[0].x() * kDegToRad,
                         std::isfinite(first.height_m) ? first.height_m : 0.0};
    }
    CityMap map = build_map(lines, o.value_or(gnss::Geodetic{}), local);
    if (report != nullptr) *report = std::move(local);
    return map;
  } catch (const Failure& e) {
    throw std::runtime_error(std::string("GeoJSON roads: ") + e.what());
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("GeoJSON roads: ") + e.what());
  }
}

CityMap read_geojson_roads(const std::string& path, const std::optional<gnss::Geodetic>& origin,
                           GeoJsonRoadReport* report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("GeoJSON roads: cannot open '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_geojson_roads(text.str(), origin, report);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("'" + path + "': " + e.what());
  }
}

CityMap load_roads(const std::string& path, const std::optional<gnss::Geodetic>& origin,
                   std::vector<double>* height_m) {
  std::string name = path;
  std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ends_with(name, ".osm") || ends_with(name, ".pbf") || ends_with(name, ".osm.bz2") ||
      ends_with(name, ".osm.gz")) {
    OsmImportOptions options;
    options.origin = origin;
    options.import_buildings = false;
    CityMap map = load_osm(path, options);
    if (height_m != nullptr) height_m->assign(map.segments.size(), kNoHeight);
    return map;
  }
  if (ends_with(name, ".geojson") || ends_with(name, ".json")) {
    GeoJsonRoadReport report;
    CityMap map = read_geojson_roads(path, origin, &report);
    if (height_m != nullptr) *height_m = std::move(report.height_m);
    return map;
  }
  throw std::runtime_error(
      "roads '" + path +
      "': unknown file type (expected .osm, .osm.pbf, .osm.bz2, .osm.gz, .geojson or .json)");
}

}  // namespace urbantoll::map
