// Tests of reading zones files: the three real data sets (polygon and hole counts, ids, areas in a
// local frame), GeoJSON holes and nesting, exempt roads, malformed files with located errors, and
// which zones a road map enters (zone_coverage).
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>

#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/zones/exempt_roads.hpp"
#include "tolling/zones/zone_coverage.hpp"
#include "tolling/zones/zone_set.hpp"

namespace {

using urbantoll::zones::Zone;
using urbantoll::zones::ZoneError;
using urbantoll::zones::ZoneSet;

constexpr double kDeg = std::numbers::pi / 180.0;
const std::string kZones = std::string(URBANTOLL_TEST_DATA) + "/zones/";

double shoelace_m2(const std::vector<Eigen::Vector2d>& ring) {
  double twice = 0.0;
  for (std::size_t i = 0; i + 1 < ring.size(); ++i)
    twice += ring[i].x() * ring[i + 1].y() - ring[i + 1].x() * ring[i].y();
  return std::abs(0.5 * twice);
}

/// Area of zone 0 in a local frame at its first vertex: outer rings minus holes (polygons of one
/// zone in these files overlap by < 2 m², far below the ranges asserted).
double zone_area_m2(const ZoneSet& set, std::size_t zone) {
  const Eigen::Vector2d p0 = set.zones()[zone].polygons[0].outer[0];
  const urbantoll::map::LocalFrame frame({p0.y() * kDeg, p0.x() * kDeg, 0.0});
  double area = 0.0;
  for (const auto& p : set.zones()[zone].polygons) {
    Zone::Ring outer;
    for (const auto& q : p.outer) outer.push_back(frame.to_en(q.y() * kDeg, q.x() * kDeg));
    area += shoelace_m2(outer);
    for (const auto& h : p.holes) {
      Zone::Ring hole;
      for (const auto& q : h) hole.push_back(frame.to_en(q.y() * kDeg, q.x() * kDeg));
      area -= shoelace_m2(hole);
    }
  }
  return area;
}

std::string expect_error(const std::string& text) {
  try {
    (void)ZoneSet::parse(text, "bad.geojson");
  } catch (const ZoneError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no ZoneError for " << text;
  return "";
}

TEST(ZonesLoad, LondonCczIsOneZoneOfThreeSeparateAreas) {
  const ZoneSet set = ZoneSet::load(kZones + "london-ccz/london-ccz.json");
  ASSERT_EQ(set.zones().size(), 1u);
  const Zone& ccz = set.zones()[0];
  EXPECT_EQ(ccz.id, "london-ccz");  // no feature ids: the file's stem
  EXPECT_EQ(set.find("london-ccz"), 0);
  // CSS Areas 2 and 3 are not inside area 1 (checked geometrically by ZoneSet's nesting): 3
  // polygons, no hole.
  ASSERT_EQ(ccz.polygons.size(), 3u);
  for (const auto& p : ccz.polygons) EXPECT_TRUE(p.holes.empty());
  EXPECT_EQ(ccz.polygons[0].outer.size(), 1103u);
  EXPECT_NE(ccz.properties_json.find("CSS Area 1"), std::string::npos);
  // TfL gives the zone as about 21 km² (8 sq mi = 20.7 km²); the polygons' planar area is 21.35 km².
  const double area_km2 = zone_area_m2(set, 0) / 1e6;
  EXPECT_GT(area_km2, 20.5);
  EXPECT_LT(area_km2, 22.0);
}

TEST(ZonesLoad, IdOverrideMakesOneZone) {
  urbantoll::zones::ZoneLoadOptions options;
  options.zone_id = "ccz";
  options.zone_name = "Congestion Charge";
  const ZoneSet set = ZoneSet::load(kZones + "london-ccz/london-ccz.json", options);
  ASSERT_EQ(set.zones().size(), 1u);
  EXPECT_EQ(set.zones()[0].id, "ccz");
  EXPECT_EQ(set.zones()[0].name, "Congestion Charge");
  options.zone_id.clear();
  EXPECT_THROW((void)ZoneSet::load(kZones + "london-ccz/london-ccz.json", options), ZoneError);
}

TEST(ZonesLoad, ParisZfeKeepsItsIdAndRules) {
  const ZoneSet set = ZoneSet::load(kZones + "paris-zfe/exemple-valide-zone.geojson");
  ASSERT_EQ(set.zones().size(), 1u);
  const Zone& zfe = set.zones()[0];
  EXPECT_EQ(zfe.id, "200046977-ZFE-001");
  ASSERT_EQ(zfe.polygons.size(), 1u);
  EXPECT_EQ(zfe.polygons[0].outer.size(), 789u);
  const auto props = nlohmann::json::parse(zfe.properties_json);
  EXPECT_EQ(props.at("vp_horaires"), "Mo-Fr 08:00-20:00; PH off");
  EXPECT_EQ(props.at("vp_critair"), "V4");
  // The ring follows the boulevard périphérique (Paris without its two woods is ~87 km²); an
  // independent equirectangular estimate of the same ring gives 80.6 km².
  const double area_km2 = zone_area_m2(set, 0) / 1e6;
  EXPECT_GT(area_km2, 78.0);
  EXPECT_LT(area_km2, 83.0);
}

TEST(ZonesLoad, BerlinRingList) {
  const ZoneSet set = ZoneSet::load(kZones + "berlin-lez/berlin-lez.json");
  ASSERT_EQ(set.zones().size(), 1u);
  EXPECT_EQ(set.zones()[0].id, "berlin-lez");
  ASSERT_EQ(set.zones()[0].polygons.size(), 1u);
  EXPECT_EQ(set.zones()[0].polygons[0].outer.size(), 231u);
  // Berlin's Umweltzone (inside the S-Bahn ring) is officially 88 km².
  const double area_km2 = zone_area_m2(set, 0) / 1e6;
  EXPECT_GT(area_km2, 85.0);
  EXPECT_LT(area_km2, 90.0);
}

TEST(ZonesLoad, ParisExemptRoads) {
  const auto roads =
      urbantoll::zones::load_exempt_roads(kZones + "paris-zfe/exemple-valide-voie-speciale.geojson");
  ASSERT_EQ(roads.size(), 4u);
  EXPECT_EQ(roads[0].id, "TRONROUT0000000000176896");
  EXPECT_EQ(roads[0].line_lonlat_deg.size(), 2u);
  EXPECT_EQ(roads[3].line_lonlat_deg.size(), 18u);
}

TEST(ZonesLoad, SegmentsAlongAnExemptRoad) {
  urbantoll::map::CityMap map;
  map.origin = {48.85 * kDeg, 2.35 * kDeg, 0.0};
  const urbantoll::map::LocalFrame frame(map.origin);
  map.nodes = {{0, {0.0, 0.0}}, {0, {100.0, 0.0}}, {0, {100.0, 100.0}}};
  map.segments.resize(2);
  map.segments[0].id = "1:0", map.segments[0].from_node = 0, map.segments[0].to_node = 1;
  map.segments[1].id = "1:1", map.segments[1].from_node = 1, map.segments[1].to_node = 2;
  urbantoll::zones::ExemptRoad road;
  road.id = "r";
  for (const Eigen::Vector2d& en : {Eigen::Vector2d(-5.0, 1.0), Eigen::Vector2d(105.0, 1.0)}) {
    const auto g = frame.to_geodetic(en);
    road.line_lonlat_deg.emplace_back(g.lon_rad / kDeg, g.lat_rad / kDeg);
  }
  EXPECT_EQ(urbantoll::zones::segments_along(map, {road}, 2.0), std::vector<std::string>{"1:0"});
  EXPECT_TRUE(urbantoll::zones::segments_along(map, {road}, 0.5).empty());
}

TEST(ZonesLoad, GeoJsonHolesAndNestedFeatures) {
  const std::string text = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "properties": {"id": "a"}, "geometry": {"type": "Polygon", "coordinates": [
      [[0, 0], [0.01, 0], [0.01, 0.01], [0, 0.01], [0, 0]],
      [[0.002, 0.002], [0.004, 0.002], [0.004, 0.004], [0.002, 0.004], [0.002, 0.002]]]}},
    {"type": "Feature", "properties": {"id": "a"}, "geometry": {"type": "Polygon", "coordinates": [
      [[0.006, 0.006], [0.008, 0.006], [0.008, 0.008], [0.006, 0.008], [0.006, 0.006]]]}},
    {"type": "Feature", "properties": {"zone": "b", "name": "Bee"}, "geometry": {"type": "MultiPolygon", "coordinates": [
      [[[1, 1], [1.01, 1], [1.01, 1.01], [1, 1]]], [[[2, 2], [2.01, 2], [2.01, 2.01], [2, 2]]]]}},
    {"type": "Feature", "properties": {}, "geometry": {"type": "Polygon", "coordinates": [
      [[3, 3], [3.01, 3], [3.01, 3.01], [3, 3]]]}}]})";
  const ZoneSet set = ZoneSet::parse(text, "t.geojson");
  ASSERT_EQ(set.zones().size(), 3u);
  EXPECT_EQ(set.zones()[0].id, "a");
  ASSERT_EQ(set.zones()[0].polygons.size(), 1u);           // the second feature is inside: a hole
  EXPECT_EQ(set.zones()[0].polygons[0].holes.size(), 2u);  // its own hole and the nested one
  EXPECT_EQ(set.zones()[1].id, "b");
  EXPECT_EQ(set.zones()[1].name, "Bee");
  EXPECT_EQ(set.zones()[1].polygons.size(), 2u);
  EXPECT_EQ(set.zones()[2].id, "zone-3");  // no id in a file with ids: the feature's index
}

TEST(ZonesLoad, MalformedFilesHaveLocatedErrors) {
  EXPECT_EQ(expect_error("{\"type\": \"Feature\",\n  \"geometry\": [1, 2,]}")
                .rfind("bad.geojson:2:21: not JSON", 0),
            0u)
      << expect_error("{\"type\": \"Feature\",\n  \"geometry\": [1, 2,]}");
  const auto square = [](const std::string& ring) {
    return R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"id": "z"},
      "geometry": {"type": "Polygon", "coordinates": [)" +
           ring + "]}}]}";
  };
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {square("[[0, 0], [1, 0], [1, 1], [0, 1]]"),
       "bad.geojson: /features/0/geometry/coordinates/0: ring not closed"},
      {square("[[0, 0], [1, 0], [0, 0]]"),
       "bad.geojson: /features/0/geometry/coordinates/0: ring of 3 points"},
      {square("[[0, 0], [1, 0], [1, 95], [0, 0]]"),
       "bad.geojson: /features/0/geometry/coordinates/0/2: latitude 95"},
      {square("[[0, 0], [181, 0], [1, 1], [0, 0]]"),
       "bad.geojson: /features/0/geometry/coordinates/0/1: longitude 181"},
      {square("[[0, 0], [1, 0], [1, \"x\"], [0, 0]]"),
       "bad.geojson: /features/0/geometry/coordinates/0/2: coordinate is not a number"},
      {square("[[0, 0], [1, 1], [1, 0], [0, 1], [0, 0]]"),
       "bad.geojson: /features/0 polygon 0: invalid polygon: Self-intersection"},
      {square(""), "bad.geojson: /features/0/geometry/coordinates: empty polygon"},
      {R"({"type": "FeatureCollection", "features": []})", "bad.geojson: no zone polygon"},
      {R"({"type": "FeatureCollection", "features": {}})", "bad.geojson: /features: missing or not an array"},
      {R"({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[0, 0], [1, 1]]}})",
       "bad.geojson: /geometry/type: 'LineString' is not Polygon or MultiPolygon"},
      {R"({"type": "Feature", "geometry": null})", "bad.geojson: /geometry: missing"},
      {R"({"type": 3})", "bad.geojson: /type: missing or not a string"},
      {R"("zones")", "bad.geojson: /: top level is neither an object nor an array"},
      {R"([[{"latitude": 52.0}]])", "bad.geojson: /0/0/longitude: missing or not a number"},
  };
  for (const auto& c : cases) {
    const std::string what = expect_error(c.text);
    EXPECT_EQ(what.rfind(c.expected, 0), 0u) << "got: " << what << "\nwanted: " << c.expected;
  }
}

TEST(ZonesLoad, ConstructorRejectsNanAndDuplicateIds) {
  Zone z;
  z.id = "z";
  z.polygons.push_back({{{0, 0}, {1, 0}, {1, std::nan("")}, {0, 0}}, {}});
  try {
    (void)ZoneSet({z});
    ADD_FAILURE() << "NaN accepted";
  } catch (const ZoneError& e) {
    EXPECT_EQ(std::string(e.what()), "zone 0 'z' polygon 0 outer/2: coordinate is not finite");
  }
  z.polygons[0].outer = {{0, 0}, {1, 0}, {1, 1}, {0, 0}};
  EXPECT_THROW((void)ZoneSet({z, z}), ZoneError);
  EXPECT_NO_THROW((void)ZoneSet({z}));
}

// A square zone of half-width `half_m` around east/north `centre` of `frame`, as lon/lat degrees.
Zone square_zone(const std::string& id, const urbantoll::map::LocalFrame& frame, Eigen::Vector2d centre,
                 double half_m) {
  Zone z;
  z.id = id;
  Zone::Ring ring;
  for (const Eigen::Vector2d& d : {Eigen::Vector2d(-1, -1), Eigen::Vector2d(1, -1), Eigen::Vector2d(1, 1),
                                   Eigen::Vector2d(-1, 1), Eigen::Vector2d(-1, -1)}) {
    const auto g = frame.to_geodetic(centre + half_m * d);
    ring.emplace_back(g.lon_rad / kDeg, g.lat_rad / kDeg);
  }
  z.polygons.push_back({ring, {}});
  return z;
}

// Which zones a road map enters: a zone crossed by a segment, one a segment runs inside, one inside
// the network's loop but entered by no segment, one a metre from a node, one in another city, one on
// the far side of the Earth (its box misses the roads', so it is not projected).
TEST(ZonesRoadCoverage, ZonesTheRoadsEnter) {
  urbantoll::map::CityMap map;
  map.origin = {51.5 * kDeg, -0.1 * kDeg, 0.0};
  const urbantoll::map::LocalFrame frame(map.origin);
  // A 400 m square loop of four segments from (0, 0).
  map.nodes = {{0, {0.0, 0.0}}, {0, {400.0, 0.0}}, {0, {400.0, 400.0}}, {0, {0.0, 400.0}}};
  for (std::uint32_t k = 0; k < 4; ++k) {
    urbantoll::map::RoadSegment s;
    s.id = "1:" + std::to_string(k);
    s.from_node = k;
    s.to_node = (k + 1) % 4;
    map.segments.push_back(s);
  }
  const ZoneSet set(
      {square_zone("crossed", frame, {0.0, 200.0}, 50.0),
       square_zone("along", frame, {440.0, 200.0}, 50.0),  // holds 100 m of x = 400
       square_zone("inside-loop", frame, {200.0, 200.0}, 100.0),
       square_zone("near", frame, {-51.0, -51.0}, 50.0),  // 1.4 m from node 0
       square_zone("berlin", urbantoll::map::LocalFrame({52.5 * kDeg, 13.4 * kDeg, 0.0}), {0.0, 0.0}, 2000.0),
       square_zone("antipode", urbantoll::map::LocalFrame({-51.5 * kDeg, 179.9 * kDeg, 0.0}), {0.0, 0.0},
                   2000.0)});
  const auto planar = set.in_frame(frame);
  const urbantoll::zones::RoadCoverage c = urbantoll::zones::road_coverage(set, *planar, map);
  EXPECT_EQ(c.reached, (std::vector<bool>{true, true, false, false, false, false}));
  EXPECT_EQ(c.reached_count(), 2u);
  // The roads' box: the loop's corners, 400 m = 0.0036 deg of latitude, 0.0058 deg of longitude
  // (the plane's east point lies 1.3 cm below the origin's latitude: 1.1e-7 deg).
  EXPECT_NEAR(c.roads_box.west_deg, -0.1, 1e-9);
  EXPECT_NEAR(c.roads_box.south_deg, 51.5, 1e-6);
  EXPECT_NEAR(c.roads_box.east_deg, -0.1 + 400.0 / (6378137.0 * std::cos(51.5 * kDeg)) / kDeg, 2e-5);
  EXPECT_NEAR(c.roads_box.north_deg, 51.5 + 0.0036, 1e-4);
  EXPECT_LT(c.zones_box.south_deg, -51.0);  // the antipode's zone
  EXPECT_GT(c.zones_box.north_deg, 52.5);   // Berlin's
  EXPECT_EQ(c.roads_box.to_string(), "lon -0.1000..-0.0942, lat 51.5000..51.5036");

  // Without segments nothing is reached and the roads' box is empty.
  map.segments.clear();
  const urbantoll::zones::RoadCoverage none = urbantoll::zones::road_coverage(set, *planar, map);
  EXPECT_EQ(none.reached_count(), 0u);
  EXPECT_TRUE(none.roads_box.empty());
  EXPECT_EQ(none.roads_box.to_string(), "empty");
  EXPECT_FALSE(none.roads_box.intersects(none.zones_box));
}

// The real data: the London CCZ meets the St George's extract; Berlin's LEZ does not (its box lies
// 1000 km away from the roads').
TEST(ZonesRoadCoverage, LondonRoadsMeetTheCczNotBerlinsZone) {
  urbantoll::map::OsmImportOptions o;
  o.import_buildings = false;
  const auto map = urbantoll::map::load_osm(
      std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm", o);
  const urbantoll::map::LocalFrame frame(map.origin);
  const ZoneSet ccz = ZoneSet::load(kZones + "london-ccz/london-ccz.json");
  const ZoneSet lez = ZoneSet::load(kZones + "berlin-lez/berlin-lez.json");
  const auto london = urbantoll::zones::road_coverage(ccz, *ccz.in_frame(frame), map);
  EXPECT_EQ(london.reached, std::vector<bool>{true});
  EXPECT_TRUE(london.zones_box.intersects(london.roads_box));
  const auto berlin = urbantoll::zones::road_coverage(lez, *lez.in_frame(frame), map);
  EXPECT_EQ(berlin.reached, std::vector<bool>{false});
  EXPECT_FALSE(berlin.zones_box.intersects(berlin.roads_box));
  EXPECT_GT(berlin.zones_box.west_deg, 13.0);
  EXPECT_LT(berlin.zones_box.east_deg, 13.6);
  EXPECT_GT(berlin.roads_box.west_deg, -0.2);
  EXPECT_LT(berlin.roads_box.east_deg, 0.0);
  EXPECT_GT(berlin.roads_box.south_deg, 51.4);
  EXPECT_LT(berlin.roads_box.north_deg, 51.6);
}

}  // namespace
