// Tests of roads from GeoJSON: the write -> read round trip of the London roads (ids, properties,
// lengths within 1 mm, connectivity), origins, polylines and node merging, road heights,
// load_roads' dispatch, and every kind of malformed input giving a located error.
#include "tolling/map/roads_geojson.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "tolling/map/geojson.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"

namespace {

using urbantoll::gnss::Geodetic;
using urbantoll::map::CityMap;
using urbantoll::map::GeoJsonRoadReport;
using urbantoll::map::parse_geojson_roads;

constexpr double kDeg = std::numbers::pi / 180.0;
const std::string kLondon =
    std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm";

// The segments at each end of segment k, as sets of segment ids (node numbers may differ).
std::set<std::string> neighbours(const CityMap& m, std::size_t k, bool at_from) {
  std::set<std::string> ids;
  const auto node = at_from ? m.segments[k].from_node : m.segments[k].to_node;
  for (const auto s : m.segments_at_node[node]) ids.insert(m.segments[s].id);
  return ids;
}

TEST(RoadsGeoJson, RoundTripOfLondonRoads) {
  urbantoll::map::OsmImportOptions o;
  o.origin = Geodetic{51.4985 * kDeg, -0.1040 * kDeg, 47.5};
  const CityMap a = urbantoll::map::load_osm(kLondon, o);
  GeoJsonRoadReport report;
  const CityMap b = parse_geojson_roads(urbantoll::map::roads_to_geojson(a), std::nullopt, &report);
  EXPECT_NEAR(b.origin.lat_rad, a.origin.lat_rad, 1e-12);  // from urbantoll_origin
  EXPECT_NEAR(b.origin.lon_rad, a.origin.lon_rad, 1e-12);
  EXPECT_DOUBLE_EQ(b.origin.height_m, 47.5);
  ASSERT_EQ(b.segments.size(), a.segments.size());
  EXPECT_EQ(b.nodes.size(), a.nodes.size());
  EXPECT_EQ(report.segments, static_cast<std::int64_t>(a.segments.size()));
  EXPECT_EQ(report.features, static_cast<std::int64_t>(a.segments.size()));
  EXPECT_EQ(report.length_mismatch, 0);
  ASSERT_EQ(report.height_m.size(), a.segments.size());
  for (const double h : report.height_m) EXPECT_DOUBLE_EQ(h, 47.5);
  double worst_length_m = 0.0, worst_node_m = 0.0;
  for (std::size_t k = 0; k < a.segments.size(); ++k) {
    const auto &x = a.segments[k], &y = b.segments[k];
    EXPECT_EQ(y.id, x.id);
    EXPECT_EQ(y.way_id, x.way_id);
    EXPECT_EQ(y.index_in_way, x.index_in_way);
    EXPECT_EQ(y.oneway, x.oneway);
    EXPECT_EQ(y.highway, x.highway);
    EXPECT_EQ(y.name, x.name);
    EXPECT_EQ(y.lanes, x.lanes);
    EXPECT_DOUBLE_EQ(y.width_m, x.width_m);
    worst_length_m = std::max(worst_length_m, std::abs(y.length_m - x.length_m));
    worst_node_m = std::max(worst_node_m, (b.nodes[y.from_node].en_m - a.nodes[x.from_node].en_m).norm());
    worst_node_m = std::max(worst_node_m, (b.nodes[y.to_node].en_m - a.nodes[x.to_node].en_m).norm());
    EXPECT_EQ(neighbours(b, k, true), neighbours(a, k, true)) << x.id;
    EXPECT_EQ(neighbours(b, k, false), neighbours(a, k, false)) << x.id;
  }
  EXPECT_LT(worst_length_m, 1e-3);
  EXPECT_LT(worst_node_m, 1e-3);
  // The same network: route lengths agree.
  const urbantoll::map::RoadNetwork na(a), nb(b);
  for (std::uint32_t k = 0; k + 7 < a.segments.size(); k += 5) {
    const double da = na.route_distance_m({k, 1.0}, {k + 7, 2.0}, 300.0);
    const double db = nb.route_distance_m({k, 1.0}, {k + 7, 2.0}, 300.0);
    if (std::isinf(da)) {
      EXPECT_TRUE(std::isinf(db));
    } else {
      EXPECT_NEAR(db, da, 1e-3);
    }
  }
}

const char* kTwoRoads = R"({"type": "FeatureCollection", "features": [
  {"type": "Feature", "properties": {"id": "w", "oneway": "yes", "lanes": 3, "height_m": 12.5},
   "geometry": {"type": "LineString", "coordinates": [[2.0, 48.0], [2.001, 48.0], [2.001, 48.001]]}},
  {"type": "Feature", "properties": {"id": 77, "width_m": 8, "highway": "primary", "name": "Rue"},
   "geometry": {"type": "LineString", "coordinates": [[2.00100005, 48.0], [2.002, 48.0]]}},
  {"type": "Feature", "properties": {"id": "far:3", "length_m": 5},
   "geometry": {"type": "LineString", "coordinates": [[2.0010004, 48.0], [2.0010004, 47.999]]}}
]})";

TEST(RoadsGeoJson, PolylinesNodesPropertiesAndOrigin) {
  GeoJsonRoadReport r;
  const CityMap m = parse_geojson_roads(kTwoRoads, std::nullopt, &r);
  ASSERT_EQ(m.segments.size(), 4u);
  EXPECT_EQ(m.segments[0].id, "w:0");
  EXPECT_EQ(m.segments[1].id, "w:1");
  EXPECT_EQ(m.segments[1].index_in_way, 1);
  EXPECT_EQ(m.segments[2].id, "77");
  EXPECT_EQ(m.segments[2].way_id, 77);
  EXPECT_EQ(m.segments[3].id, "far:3");
  EXPECT_EQ(m.segments[3].index_in_way, 3);
  EXPECT_EQ(m.segments[3].way_id, 0);  // "far" is no number
  EXPECT_TRUE(m.segments[0].oneway);
  EXPECT_FALSE(m.segments[2].oneway);
  EXPECT_DOUBLE_EQ(m.segments[0].width_m, 3 * 3.25);  // lanes x lane width
  EXPECT_DOUBLE_EQ(m.segments[2].width_m, 8.0);
  EXPECT_EQ(m.segments[2].highway, "primary");
  EXPECT_EQ(m.segments[2].name, "Rue");
  // 2.00100005 deg is 3.7 mm east of 2.001 deg: the same node; 2.0010004 (3 cm) is not.
  EXPECT_EQ(m.segments[2].from_node, m.segments[0].to_node);
  EXPECT_NE(m.segments[3].from_node, m.segments[0].to_node);
  EXPECT_EQ(m.nodes.size(), 6u);
  EXPECT_EQ(r.nodes, 6);
  EXPECT_EQ(r.junctions, 1);        // w:0, w:1, 77 meet
  EXPECT_EQ(r.length_mismatch, 1);  // far:3 claims 5 m, is 111 m
  ASSERT_EQ(r.height_m.size(), 4u);
  EXPECT_DOUBLE_EQ(r.height_m[1], 12.5);
  EXPECT_TRUE(std::isnan(r.height_m[2]));
  // No origin anywhere: the first position, at the first feature's height.
  EXPECT_NEAR(m.origin.lat_rad, 48.0 * kDeg, 1e-15);
  EXPECT_NEAR(m.origin.lon_rad, 2.0 * kDeg, 1e-15);
  EXPECT_DOUBLE_EQ(m.origin.height_m, 12.5);
  EXPECT_NEAR(m.nodes[m.segments[0].from_node].en_m.norm(), 0.0, 1e-9);
  EXPECT_NEAR(m.segments[0].length_m, 74.5, 0.5);
  // A given origin wins.
  const Geodetic given{48.0 * kDeg, 2.001 * kDeg, 30.0};
  const CityMap g = parse_geojson_roads(kTwoRoads, given);
  EXPECT_DOUBLE_EQ(g.origin.height_m, 30.0);
  EXPECT_NEAR(g.nodes[g.segments[0].to_node].en_m.norm(), 0.0, 1e-6);
  // The heights reach the network.
  urbantoll::map::RoadNetwork net(m);
  net.set_segment_heights(r.height_m);
  EXPECT_DOUBLE_EQ(net.segment_height_m(0), 12.5);
  EXPECT_DOUBLE_EQ(net.segment_height_m(2), m.origin.height_m);
}

void expect_error(const std::string& text, const std::string& part) {
  try {
    (void)parse_geojson_roads(text);
    ADD_FAILURE() << "no error for: " << text;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << "message: " << e.what();
    EXPECT_EQ(std::string(e.what()).rfind("GeoJSON roads: ", 0), 0u) << e.what();
  }
}

std::string one(const std::string& props, const std::string& geometry) {
  return R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"id": "ok:0"},
    "geometry": {"type": "LineString", "coordinates": [[2.0, 48.0], [2.001, 48.0]]}},
    {"type": "Feature", "properties": )" +
         props + R"(, "geometry": )" + geometry + "}]}";
}

TEST(RoadsGeoJson, MalformedInputGivesLocatedErrors) {
  const std::string line = R"({"type": "LineString", "coordinates": [[2.0, 48.0], [2.001, 48.001]]})";
  expect_error("", "not valid JSON");
  expect_error("{\"type\": \"FeatureCollection\", \"features\": [", "not valid JSON");
  expect_error("[1, 2]", "top level is not a JSON object");
  expect_error(R"({"type": "Feature"})", "not a FeatureCollection");
  expect_error(R"({"type": "FeatureCollection"})", "'features' array");
  expect_error(R"({"type": "FeatureCollection", "features": [3]})", "feature 0: not an object");
  expect_error(one(R"({"id": "x"})", R"({"type": "Point", "coordinates": [2.0, 48.0]})"),
               "feature 1 (id 'x'): geometry is not a LineString (\"Point\")");
  expect_error(one(R"({"id": "x"})", R"({"type": "Polygon", "coordinates": []})"), "not a LineString");
  expect_error(one(R"({"id": "x"})", "null"), "feature 1 (id 'x'): no 'geometry' object");
  expect_error(one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[2.0, 48.0]]})"),
               "at least 2 positions");
  expect_error(one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[2.0, 48.0], [2.0]]})"),
               "position 1 is not [lon, lat]");
  expect_error(one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[2.0, 48.0], ["a", 1]]})"),
               "position 1 is not [lon, lat]");
  // JSON has no infinities or NaN: overflowing or NaN numbers are refused by the parser.
  expect_error(one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[2.0, 1e999], [2.0, 48.0]]})"),
               "not valid JSON: [json.exception.out_of_range.406] number overflow");
  expect_error(one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[2.0, NaN], [2.0, 48.0]]})"),
               "not valid JSON");
  expect_error(
      one(R"({"id": "x"})", R"({"type": "LineString", "coordinates": [[200.0, 48.0], [2.0, 48.0]]})"),
      "outside the lon/lat range");
  expect_error(one(R"({"name": "no id"})", line), "feature 1: no 'id' property");
  expect_error(one(R"({"id": null})", line), "feature 1: no 'id' property");
  expect_error(one(R"({"id": 1.5})", line), "neither a string nor an integer");
  expect_error(one(R"({"id": ""})", line), "empty 'id'");
  expect_error(one(R"({"id": "ok:0"})", line), "feature 1 (id 'ok:0'): segment id 'ok:0' given twice");
  expect_error(one(R"({"id": "ok"})",
                   R"({"type": "LineString", "coordinates": [[2.0, 48.0], [2.001, 48.0], [2.002, 48.0]]})"),
               "segment id 'ok:0' given twice");  // a polyline's "<id>:<k>" collides
  expect_error(one(R"({"id": "x", "oneway": "maybe"})", line), "'oneway' is not");
  expect_error(one(R"({"id": "x", "lanes": 0})", line), "'lanes'");
  expect_error(one(R"({"id": "x", "lanes": "2"})", line), "'lanes'");
  expect_error(one(R"({"id": "x", "width_m": -3})", line), "'width_m' is negative");
  expect_error(one(R"({"id": "x", "width_m": "wide"})", line), "'width_m' is not a number");
  expect_error(one(R"({"id": "x", "height_m": -1e999})", line), "number overflow");
  expect_error(one(R"({"id": "x", "way_id": "7"})", line), "'way_id' is not an integer");
  expect_error(one(R"({"id": "x", "name": 3})", line), "'name' is not a string");
  expect_error(one("[]", line), "feature 1: no 'properties' object");
  expect_error(R"({"type": "FeatureCollection", "urbantoll_origin": {"lat_deg": "north", "lon_deg": 0},
                   "features": []})",
               "urbantoll_origin needs numbers lat_deg and lon_deg");
  // An empty collection is a map without roads, not an error.
  EXPECT_TRUE(parse_geojson_roads(R"({"type": "FeatureCollection", "features": []})").segments.empty());
}

TEST(RoadsGeoJson, LoadRoadsDispatchesOnTheFileName) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("roads_geojson_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto geojson = (dir / "Roads.GeoJSON").string();
  std::ofstream(geojson) << kTwoRoads;
  std::vector<double> heights;
  const CityMap g = urbantoll::map::load_roads(geojson, std::nullopt, &heights);
  EXPECT_EQ(g.segments.size(), 4u);
  ASSERT_EQ(heights.size(), 4u);
  EXPECT_DOUBLE_EQ(heights[0], 12.5);
  const CityMap o = urbantoll::map::load_roads(kLondon, std::nullopt, &heights);
  EXPECT_EQ(o.segments.size(), 307u);  // the import's count (docs/map-import.md)
  EXPECT_TRUE(o.buildings.empty());
  ASSERT_EQ(heights.size(), 307u);
  EXPECT_TRUE(std::isnan(heights[0]));
  const auto txt = (dir / "roads.txt").string();
  std::ofstream(txt) << kTwoRoads;
  try {
    (void)urbantoll::map::load_roads(txt);
    ADD_FAILURE() << "no error for a .txt file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(txt), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("unknown file type"), std::string::npos) << e.what();
  }
  const auto missing = (dir / "missing.geojson").string();
  try {
    (void)urbantoll::map::load_roads(missing);
    ADD_FAILURE() << "no error for a missing file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const auto bad = (dir / "bad.json").string();
  std::ofstream(bad) << "{ not json";
  try {
    (void)urbantoll::map::load_roads(bad);
    ADD_FAILURE() << "no error for bad JSON";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'" + bad + "': GeoJSON roads: not valid JSON"), std::string::npos)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
