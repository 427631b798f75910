// Tests of the OSM import on two real extracts (figures counted independently with python3's
// xml.etree, see the comments) and on small hand-written files for tags and malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <regex>
#include <set>
#include <stdexcept>
#include <string>

#include "tolling/map/footprint.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/tag_values.hpp"

namespace {

using urbantoll::map::CityMap;
using urbantoll::map::HeightSource;
using urbantoll::map::ImportReport;
using urbantoll::map::load_osm;
using urbantoll::map::OsmImportOptions;
using urbantoll::map::signed_area_m2;

const std::string kData = URBANTOLL_TEST_DATA;
const std::string kBerlin = kData + "/osm-berlin-neukoelln/neukolln.osm";
const std::string kLondon = kData + "/osm-london-st-georges/st_georges_cycletrack.osm";

std::string write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / ("urbantoll_map_test_" + name);
  std::ofstream(path) << text;
  return path.string();
}

// Structural checks every imported map must pass.
void check_structure(const CityMap& map) {
  std::set<std::string> ids;
  const std::regex id_format(R"((\d+):(\d+))");
  for (std::size_t i = 0; i < map.segments.size(); ++i) {
    const auto& s = map.segments[i];
    EXPECT_TRUE(ids.insert(s.id).second) << "duplicate id " << s.id;
    std::smatch m;
    ASSERT_TRUE(std::regex_match(s.id, m, id_format)) << s.id;
    EXPECT_EQ(std::stoll(m[1].str()), s.way_id);
    EXPECT_EQ(std::stoi(m[2].str()), s.index_in_way);
    ASSERT_LT(s.from_node, map.nodes.size());
    ASSERT_LT(s.to_node, map.nodes.size());
    EXPECT_NEAR(s.length_m, (map.nodes[s.to_node].en_m - map.nodes[s.from_node].en_m).norm(), 1e-9);
    EXPECT_GT(s.length_m, 0.0);
    EXPECT_LT(s.length_m, 2000.0);
    EXPECT_GT(s.width_m, 2.0);
    EXPECT_LT(s.width_m, 40.0);
    const auto& at_from = map.segments_at_node[s.from_node];
    EXPECT_NE(std::find(at_from.begin(), at_from.end(), i), at_from.end());
  }
  ASSERT_EQ(map.segments_at_node.size(), map.nodes.size());
  for (const auto& list : map.segments_at_node) {
    EXPECT_FALSE(list.empty());
    EXPECT_TRUE(std::is_sorted(list.begin(), list.end()));
  }
  for (const auto& b : map.buildings) {
    ASSERT_GE(b.footprint_en_m.size(), 3u);
    EXPECT_GT((b.footprint_en_m.front() - b.footprint_en_m.back()).norm(), 1e-4) << "closed ring " << b.id;
    const double area = signed_area_m2(b.footprint_en_m);
    EXPECT_GT(area, 1.0) << "not counter-clockwise or tiny: " << b.id;
    EXPECT_LT(area, 50000.0) << b.id;
    EXPECT_GT(b.height_m, 0.0);
    for (const auto& p : b.footprint_en_m) EXPECT_LT(p.norm(), 2000.0);  // extracts are ~1 km wide
  }
}

// Junction nodes: road nodes touched by segments of two or more different ways.
int count_junctions(const CityMap& map) {
  int n = 0;
  for (const auto& list : map.segments_at_node) {
    std::set<std::int64_t> ways;
    for (auto s : list) ways.insert(map.segments[s].way_id);
    if (ways.size() > 1) ++n;
  }
  return n;
}

// Figures computed independently with python3 xml.etree.ElementTree on the file: drivable =
// highway in {motorway, trunk, primary, secondary, tertiary, unclassified, residential,
// living_street, service} or their _link, not area=yes, access not no/private; segments = pairs
// of consecutive (deduplicated) node refs with both nodes present in the file; oneway per the rules
// of docs/map-import.md; buildings = closed ways with building != no (126) + multipolygon
// relations with building (1); of the 126 ways: 1 has height, 117 building:levels, 8 neither; the
// relation 8100093 (building:levels=3) has its inner member way 568587593 outside the extract.
TEST(MapOsmImport, BerlinFiguresMatchIndependentCount) {
  ImportReport r;
  const CityMap map = load_osm(kBerlin, {}, &r);
  SCOPED_TRACE(r.to_string());
  EXPECT_EQ(r.highway_ways_read, 211);
  EXPECT_EQ(r.ways_kept, 75);
  // way 155595021 (Wittmannsdorfer Straße) references 3 of its 5 nodes outside the extract.
  EXPECT_EQ(r.ways_missing_nodes, 1);
  EXPECT_EQ(r.segments, 266);
  EXPECT_EQ(map.segments.size(), 266u);
  EXPECT_EQ(map.nodes.size(), 267u);
  EXPECT_EQ(r.junctions, 62);
  EXPECT_EQ(count_junctions(map), 62);
  int oneway = 0;
  for (const auto& s : map.segments) oneway += s.oneway ? 1 : 0;
  EXPECT_EQ(oneway, 21);
  EXPECT_EQ(r.buildings_read, 127);
  // The relation's inner way 568587593 is not in the extract: libosmium keeps it incomplete.
  EXPECT_EQ(r.dropped_missing_members, 1);
  EXPECT_EQ(r.buildings_kept, 126);
  EXPECT_EQ(r.footprints, 126);
  EXPECT_EQ(r.buildings_repaired, 0);
  EXPECT_EQ(r.height_from_tag, 1);
  EXPECT_EQ(r.height_from_levels, 117);
  EXPECT_EQ(r.height_from_default, 8);
  check_structure(map);
}

// Same method as above: 236 highway ways, 78 drivable, 307 segments, 303 road nodes of which 66
// shared by two or more ways, 181 oneway segments; 123 closed building ways (20 with
// building:levels, none with height) + 2 multipolygon relations (1026363, 13656740, no height tags).
TEST(MapOsmImport, LondonFiguresMatchIndependentCount) {
  ImportReport r;
  const CityMap map = load_osm(kLondon, {}, &r);
  SCOPED_TRACE(r.to_string());
  EXPECT_EQ(r.highway_ways_read, 236);
  EXPECT_EQ(r.ways_kept, 78);
  EXPECT_EQ(r.ways_missing_nodes, 0);
  EXPECT_EQ(r.segments, 307);
  EXPECT_EQ(map.nodes.size(), 303u);
  EXPECT_EQ(count_junctions(map), 66);
  int oneway = 0;
  for (const auto& s : map.segments) oneway += s.oneway ? 1 : 0;
  EXPECT_EQ(oneway, 181);
  EXPECT_EQ(r.buildings_read, 125);
  EXPECT_EQ(r.buildings_kept, 125);
  EXPECT_EQ(r.inner_rings_ignored, 1);  // relation 1026363's inner way 66084651
  EXPECT_EQ(r.height_from_tag, 0);
  EXPECT_EQ(r.height_from_levels, 20);
  EXPECT_EQ(r.height_from_default, 105);
  for (const auto& b : map.buildings) {
    if (b.height_source == HeightSource::CityDefault) {
      EXPECT_DOUBLE_EQ(b.height_m, 10.0);
    }
  }
  check_structure(map);
}

TEST(MapOsmImport, DefaultOriginIsBoundingBoxCentre) {
  const CityMap map = load_osm(kBerlin);
  // Extremes of the node lat/lon in neukolln.osm (python3 min/max over <node>):
  // lat 52.4692866 .. 52.4768470, lon 13.4333047 .. 13.4468963 -- checked loosely here.
  const double lat_deg = map.origin.lat_rad * 180.0 / std::numbers::pi;
  const double lon_deg = map.origin.lon_rad * 180.0 / std::numbers::pi;
  EXPECT_NEAR(lat_deg, 52.473, 0.01);
  EXPECT_NEAR(lon_deg, 13.440, 0.01);
  EXPECT_EQ(map.origin.height_m, 0.0);
  OsmImportOptions o;
  o.origin =
      urbantoll::gnss::Geodetic{52.47 * std::numbers::pi / 180.0, 13.44 * std::numbers::pi / 180.0, 40.0};
  const CityMap shifted = load_osm(kBerlin, o);
  EXPECT_EQ(shifted.origin.height_m, 40.0);
  ASSERT_EQ(shifted.nodes.size(), map.nodes.size());
  // Same nodes, translated by the origin shift (a few hundred metres, rotation negligible).
  const Eigen::Vector2d d0 = shifted.nodes[0].en_m - map.nodes[0].en_m;
  const Eigen::Vector2d d1 = shifted.nodes[100].en_m - map.nodes[100].en_m;
  EXPECT_GT(d0.norm(), 50.0);
  EXPECT_NEAR((d0 - d1).norm(), 0.0, 0.05);
}

const char* kSmallOsm = R"(<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6">
  <node id="1" lat="48.0000" lon="2.0000"/>
  <node id="2" lat="48.0000" lon="2.0010"/>
  <node id="3" lat="48.0000" lon="2.0020"/>
  <node id="4" lat="48.0010" lon="2.0010"/>
  <node id="5" lat="48.0020" lon="2.0010"/>
  <node id="10" lat="48.0005" lon="2.0030"/>
  <node id="11" lat="48.0005" lon="2.0032"/>
  <node id="12" lat="48.0007" lon="2.0032"/>
  <node id="13" lat="48.0007" lon="2.0030"/>
  <node id="20" lat="48.0012" lon="2.0030"/>
  <node id="21" lat="48.0014" lon="2.0032"/>
  <node id="22" lat="48.0012" lon="2.0032"/>
  <node id="23" lat="48.0014" lon="2.0030"/>
  <node id="30" lat="48.0020" lon="2.0030"/>
  <node id="31" lat="48.0020" lon="2.0031"/>
  <node id="32" lat="48.0020" lon="2.0032"/>
  <way id="100"><nd ref="1"/><nd ref="2"/><nd ref="3"/>
    <tag k="highway" v="primary"/><tag k="width" v="7 m"/><tag k="name" v="Rue A"/></way>
  <way id="101"><nd ref="2"/><nd ref="4"/><nd ref="5"/>
    <tag k="highway" v="residential"/><tag k="oneway" v="-1"/><tag k="lanes" v="2"/></way>
  <way id="102"><nd ref="4"/><nd ref="99"/><nd ref="3"/>
    <tag k="highway" v="tertiary"/><tag k="junction" v="roundabout"/></way>
  <way id="103"><nd ref="1"/><nd ref="4"/><tag k="highway" v="service"/><tag k="access" v="private"/></way>
  <way id="104"><nd ref="1"/><nd ref="5"/><tag k="highway" v="footway"/></way>
  <way id="105"><nd ref="1"/><nd ref="3"/><nd ref="5"/><nd ref="1"/>
    <tag k="highway" v="pedestrian"/><tag k="area" v="yes"/></way>
  <way id="106"><nd ref="3"/><nd ref="5"/><tag k="highway" v="unclassified"/><tag k="oneway" v="yes"/></way>
  <way id="200"><nd ref="10"/><nd ref="11"/><nd ref="12"/><nd ref="13"/><nd ref="10"/>
    <tag k="building" v="yes"/><tag k="height" v="12 m"/></way>
  <way id="201"><nd ref="13"/><nd ref="12"/><nd ref="11"/><nd ref="10"/><nd ref="13"/>
    <tag k="building" v="house"/><tag k="building:levels" v="2"/><tag k="roof:levels" v="1"/></way>
  <way id="202"><nd ref="20"/><nd ref="21"/><nd ref="22"/><nd ref="23"/><nd ref="20"/>
    <tag k="building" v="yes"/><tag k="height" v="40 ft"/></way>
  <way id="203"><nd ref="30"/><nd ref="31"/><nd ref="32"/><nd ref="30"/><tag k="building" v="yes"/></way>
  <way id="204"><nd ref="10"/><nd ref="11"/><nd ref="12"/><tag k="building" v="yes"/></way>
  <way id="205"><nd ref="10"/><nd ref="98"/><nd ref="12"/><nd ref="10"/><tag k="building" v="yes"/></way>
  <way id="206"><nd ref="10"/><nd ref="11"/><nd ref="12"/><nd ref="13"/><nd ref="10"/><tag k="building" v="no"/></way>
</osm>
)";

TEST(MapOsmImport, TagsOnewayWidthHeightsAndSkips) {
  ImportReport r;
  const CityMap map = load_osm(write_temp("small.osm", kSmallOsm), {}, &r);
  SCOPED_TRACE(r.to_string());
  std::map<std::string, const urbantoll::map::RoadSegment*> by_id;
  for (const auto& s : map.segments) by_id[s.id] = &s;
  // 100: 2 segments, 101: 2, 102: only 0 and 1 reference the missing node 99 -> none, 106: 1.
  EXPECT_EQ(map.segments.size(), 5u);
  EXPECT_EQ(r.highway_ways_read, 7);
  EXPECT_EQ(r.ways_kept, 3 + 0 + 0);  // 100, 101, 106 (102 has no segment with both nodes)
  EXPECT_EQ(r.ways_no_access, 1);
  EXPECT_EQ(r.ways_not_drivable, 2);  // footway, pedestrian (area checked after class)
  EXPECT_EQ(r.ways_missing_nodes, 1);
  EXPECT_EQ(r.segments_skipped_missing_nodes, 2);
  ASSERT_TRUE(by_id.count("100:0") && by_id.count("100:1") && by_id.count("101:0") && by_id.count("101:1"));
  const auto& a0 = *by_id["100:0"];
  EXPECT_DOUBLE_EQ(a0.width_m, 7.0);
  EXPECT_FALSE(a0.oneway);
  EXPECT_EQ(a0.name, "Rue A");
  EXPECT_EQ(map.nodes[a0.from_node].osm_id, 1);
  EXPECT_EQ(map.nodes[a0.to_node].osm_id, 2);
  EXPECT_NEAR(a0.length_m, 74.6, 0.3);  // 0.001 deg of longitude at 48 deg N
  // oneway=-1: segment k still counts in the way's node order, travel goes from node k+1 to k.
  const auto& b0 = *by_id["101:0"];
  EXPECT_TRUE(b0.oneway);
  EXPECT_EQ(map.nodes[b0.from_node].osm_id, 4);
  EXPECT_EQ(map.nodes[b0.to_node].osm_id, 2);
  EXPECT_DOUBLE_EQ(b0.width_m, 2 * 3.25);
  EXPECT_EQ(b0.lanes, 2);
  const auto& c0 = *by_id["106:0"];
  EXPECT_TRUE(c0.oneway);
  EXPECT_EQ(map.nodes[c0.from_node].osm_id, 3);
  EXPECT_DOUBLE_EQ(c0.width_m, 5.5);  // unclassified, by class
  // Node 2 is shared by ways 100 and 101: one RoadNode, three segments touch it.
  EXPECT_EQ(a0.to_node, b0.to_node);
  EXPECT_EQ(map.segments_at_node[a0.to_node].size(), 3u);

  // Buildings: 200 (height "12 m"), 201 (clockwise, 2+1 levels), 202 ("40 ft" not understood ->
  // default), 203 (collinear -> degenerate), 204 (not closed), 205 (missing node), 206 (building=no).
  EXPECT_EQ(r.buildings_read, 6);
  EXPECT_EQ(r.dropped_not_closed, 1);
  EXPECT_EQ(r.dropped_missing_nodes, 1);
  EXPECT_EQ(r.dropped_assembly_failed, 0);
  EXPECT_EQ(r.dropped_degenerate, 1);
  EXPECT_EQ(r.buildings_kept, 3);
  EXPECT_EQ(r.buildings_repaired, 1);  // 202 is a bow tie (20-21-22-23)
  EXPECT_EQ(r.height_tags_unparsed, 1);
  std::map<std::int64_t, std::vector<const urbantoll::map::Building*>> b;
  for (const auto& x : map.buildings) b[x.id].push_back(&x);
  ASSERT_EQ(b[200].size(), 1u);
  EXPECT_DOUBLE_EQ(b[200][0]->height_m, 12.0);
  EXPECT_EQ(b[200][0]->height_source, HeightSource::TagHeight);
  ASSERT_EQ(b[201].size(), 1u);
  EXPECT_DOUBLE_EQ(b[201][0]->height_m, 9.0);
  EXPECT_EQ(b[201][0]->height_source, HeightSource::BuildingLevels);
  EXPECT_GT(signed_area_m2(b[201][0]->footprint_en_m), 0.0);  // re-oriented
  // 0.0002 deg lon x 0.0002 deg lat at 48 N: 14.9 m x 22.2 m
  EXPECT_NEAR(signed_area_m2(b[200][0]->footprint_en_m), 14.88 * 22.24, 3.0);
  // The bow tie becomes two triangles, each a quarter of the square.
  ASSERT_EQ(b[202].size(), 2u);
  EXPECT_EQ(b[202][0]->height_source, HeightSource::CityDefault);
  EXPECT_NEAR(signed_area_m2(b[202][0]->footprint_en_m), 14.88 * 22.24 / 4, 2.0);
  EXPECT_EQ(b.count(206), 0u);
  check_structure(map);
}

TEST(MapOsmImport, TruncatedFileIsAnError) {
  std::ifstream in(kLondon);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string path = write_temp("truncated.osm", text.substr(0, text.size() / 2));
  try {
    (void)load_osm(path);
    FAIL() << "no error for a truncated file";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(MapOsmImport, NonXmlIsAnError) {
  const std::string path = write_temp("garbage.osm", "this is not xml at all\n{\"type\": 1}\n");
  EXPECT_THROW((void)load_osm(path), std::runtime_error);
  const std::string wrong_root =
      write_temp("wrong_root.osm", "<?xml version=\"1.0\"?><html><body/></html>\n");
  EXPECT_THROW((void)load_osm(wrong_root), std::runtime_error);
  EXPECT_THROW((void)load_osm(write_temp("empty.osm", "")), std::runtime_error);
  EXPECT_THROW((void)load_osm(kData + "/no/such/file.osm"), std::runtime_error);
}

TEST(MapTagValues, MetresCountsLevels) {
  using urbantoll::map::parse_count;
  using urbantoll::map::parse_levels;
  using urbantoll::map::parse_metres;
  EXPECT_EQ(parse_metres("12"), 12.0);
  EXPECT_EQ(parse_metres("12.5"), 12.5);
  EXPECT_EQ(parse_metres(" 12 m"), 12.0);
  EXPECT_EQ(parse_metres("7m"), 7.0);
  EXPECT_EQ(parse_metres("7,5"), 7.5);
  EXPECT_FALSE(parse_metres("40 ft"));
  EXPECT_FALSE(parse_metres("12'"));
  EXPECT_FALSE(parse_metres("-3"));
  EXPECT_FALSE(parse_metres("0"));
  EXPECT_FALSE(parse_metres("nan"));
  EXPECT_FALSE(parse_metres(""));
  EXPECT_EQ(parse_count("2"), 2);
  EXPECT_FALSE(parse_count("2;3"));
  EXPECT_FALSE(parse_count("0"));
  EXPECT_FALSE(parse_count("1.5"));
  EXPECT_EQ(parse_levels("2.5"), 2.5);
  EXPECT_EQ(parse_levels("0"), 0.0);
  EXPECT_FALSE(parse_levels("3-4"));
}

TEST(MapFootprint, CleanerOrientsRepairsAndDrops) {
  const urbantoll::map::FootprintCleaner cleaner(1.0);
  const std::vector<Eigen::Vector2d> cw{{0, 0}, {0, 10}, {10, 10}, {10, 0}, {0, 0}};
  auto c = cleaner.clean(cw);
  EXPECT_EQ(c.status, urbantoll::map::FootprintStatus::Ok);
  ASSERT_EQ(c.polygons.size(), 1u);
  EXPECT_EQ(c.polygons[0].size(), 4u);
  EXPECT_DOUBLE_EQ(signed_area_m2(c.polygons[0]), 100.0);
  const std::vector<Eigen::Vector2d> bowtie{{0, 0}, {10, 10}, {10, 0}, {0, 10}};
  c = cleaner.clean(bowtie);
  EXPECT_EQ(c.status, urbantoll::map::FootprintStatus::Repaired);
  EXPECT_FALSE(c.reason.empty());
  ASSERT_EQ(c.polygons.size(), 2u);
  for (const auto& p : c.polygons) EXPECT_NEAR(signed_area_m2(p), 25.0, 1e-9);
  const std::vector<Eigen::Vector2d> tiny{{0, 0}, {0.5, 0}, {0.5, 0.5}};
  EXPECT_EQ(cleaner.clean(tiny).status, urbantoll::map::FootprintStatus::Degenerate);
  const std::vector<Eigen::Vector2d> line{{0, 0}, {5, 0}, {10, 0}};
  EXPECT_EQ(cleaner.clean(line).status, urbantoll::map::FootprintStatus::Degenerate);
}

// The classes and access tags a car may not drive are left out (docs/map-import.md, "Roads"); the
// most specific access tag decides (motorcar over motor_vehicle over vehicle over access).
const char* kAccessOsm = R"(<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6">
  <node id="1" lat="48.0000" lon="2.0000"/>
  <node id="2" lat="48.0000" lon="2.0010"/>
  <way id="1"><nd ref="1"/><nd ref="2"/><tag k="highway" v="footway"/></way>
  <way id="2"><nd ref="1"/><nd ref="2"/><tag k="highway" v="cycleway"/></way>
  <way id="3"><nd ref="1"/><nd ref="2"/><tag k="highway" v="path"/></way>
  <way id="4"><nd ref="1"/><nd ref="2"/><tag k="highway" v="steps"/></way>
  <way id="5"><nd ref="1"/><nd ref="2"/><tag k="highway" v="pedestrian"/></way>
  <way id="6"><nd ref="1"/><nd ref="2"/><tag k="highway" v="bridleway"/></way>
  <way id="7"><nd ref="1"/><nd ref="2"/><tag k="highway" v="platform"/></way>
  <way id="8"><nd ref="1"/><nd ref="2"/><tag k="highway" v="corridor"/></way>
  <way id="9"><nd ref="1"/><nd ref="2"/><tag k="highway" v="construction"/><tag k="construction" v="primary"/></way>
  <way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="proposed"/></way>
  <way id="11"><nd ref="1"/><nd ref="2"/><tag k="highway" v="raceway"/></way>
  <way id="12"><nd ref="1"/><nd ref="2"/><tag k="highway" v="bus_guideway"/></way>
  <way id="13"><nd ref="1"/><nd ref="2"/><tag k="highway" v="escape"/></way>
  <way id="14"><nd ref="1"/><nd ref="2"/><tag k="highway" v="busway"/></way>
  <way id="20"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/><tag k="access" v="no"/></way>
  <way id="21"><nd ref="1"/><nd ref="2"/><tag k="highway" v="service"/><tag k="access" v="private"/></way>
  <way id="22"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/><tag k="motor_vehicle" v="no"/></way>
  <way id="23"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/><tag k="motorcar" v="no"/></way>
  <way id="24"><nd ref="1"/><nd ref="2"/><tag k="highway" v="tertiary"/><tag k="vehicle" v="no"/></way>
  <way id="25"><nd ref="1"/><nd ref="2"/><tag k="highway" v="primary"/><tag k="motor_vehicle" v="yes"/><tag k="motorcar" v="no"/></way>
  <way id="30"><nd ref="1"/><nd ref="2"/><tag k="highway" v="service"/></way>
  <way id="31"><nd ref="1"/><nd ref="2"/><tag k="highway" v="service"/><tag k="service" v="parking_aisle"/></way>
  <way id="32"><nd ref="1"/><nd ref="2"/><tag k="highway" v="service"/><tag k="access" v="no"/><tag k="motorcar" v="yes"/></way>
  <way id="33"><nd ref="1"/><nd ref="2"/><tag k="highway" v="living_street"/><tag k="motor_vehicle" v="destination"/></way>
  <way id="34"><nd ref="1"/><nd ref="2"/><tag k="highway" v="residential"/><tag k="access" v="no"/><tag k="bus" v="yes"/></way>
</osm>
)";

TEST(MapOsmImport, CarsDriveOnlyDrivableClassesOpenToThem) {
  const std::string path = write_temp("access.osm", kAccessOsm);
  ImportReport r;
  const CityMap map = load_osm(path, {}, &r);
  SCOPED_TRACE(r.to_string());
  std::set<std::int64_t> ways;
  for (const auto& s : map.segments) ways.insert(s.way_id);
  EXPECT_EQ(ways, (std::set<std::int64_t>{30, 31, 32, 33}));
  EXPECT_EQ(r.highway_ways_read, 25);
  EXPECT_EQ(r.ways_not_drivable, 14);
  EXPECT_EQ(r.ways_no_access, 7);  // 20-25 and 34 (bus=yes opens it to buses only)
  EXPECT_EQ(r.ways_kept, 4);

  OsmImportOptions all;
  all.include_private_access = true;
  ImportReport r2;
  (void)load_osm(path, all, &r2);
  EXPECT_EQ(r2.ways_no_access, 0);
  EXPECT_EQ(r2.ways_kept, 11);
}

TEST(MapOsmImport, HighwayUseAndCarAccess) {
  using urbantoll::map::car_access_closed;
  using urbantoll::map::highway_use;
  using urbantoll::map::HighwayUse;
  for (const char* c : {"motorway", "trunk_link", "primary", "secondary_link", "tertiary", "unclassified",
                        "residential", "living_street", "service"})
    EXPECT_EQ(highway_use(c), HighwayUse::Drivable) << c;
  for (const char* c :
       {"footway", "cycleway", "path", "steps", "pedestrian", "bridleway", "platform", "corridor",
        "construction", "proposed", "raceway", "bus_guideway", "busway", "escape"})
    EXPECT_EQ(highway_use(c), HighwayUse::NotForCars) << c;
  for (const char* c : {"track", "road", "scene", ""}) EXPECT_EQ(highway_use(c), HighwayUse::Unknown) << c;
  EXPECT_FALSE(car_access_closed("", "", "", ""));
  EXPECT_TRUE(car_access_closed("no", "", "", ""));
  EXPECT_TRUE(car_access_closed("private", "", "", ""));
  EXPECT_FALSE(car_access_closed("yes", "", "", ""));
  EXPECT_TRUE(car_access_closed("", "no", "", ""));
  EXPECT_TRUE(car_access_closed("", "", "no", ""));
  EXPECT_TRUE(car_access_closed("", "", "", "no"));
  EXPECT_FALSE(car_access_closed("no", "", "", "yes"));
  EXPECT_FALSE(car_access_closed("private", "no", "destination", ""));
  EXPECT_TRUE(car_access_closed("", "", "yes", "no"));
}

}  // namespace
