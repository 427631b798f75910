// OSM files saved by editors before upload (JOSM) carry negative ids for new objects: the import
// must keep them like any other id (segment ids "-10:0"), and count what it drops.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <string>

#include "tolling/map/osm_import.hpp"

namespace {

using urbantoll::map::CityMap;
using urbantoll::map::HeightSource;
using urbantoll::map::ImportReport;
using urbantoll::map::load_osm;

const std::string kJosm = std::string(URBANTOLL_TEST_DATA) + "/osm-josm-negative-ids/josm_new_objects.osm";

// Figures counted by hand on the file (tests/data/osm-josm-negative-ids/SOURCE.md): highway ways
// -10 (3 nodes), -11, 12 (uploaded, from new node -103 to uploaded node 5), -51 (its second node
// -160 is deleted, so it has no segment), -50 (deleted, skipped); the building way -20 (4 levels)
// and the multipolygon relation -30 (outer -31, inner -32, height 15).
TEST(MapOsmNegativeIds, JosmFileWithNewObjectsImports) {
  ImportReport r;
  const CityMap map = load_osm(kJosm, {}, &r);
  SCOPED_TRACE(r.to_string());
  std::map<std::string, const urbantoll::map::RoadSegment*> by_id;
  for (const auto& s : map.segments) by_id[s.id] = &s;
  ASSERT_EQ(map.segments.size(), 4u);
  ASSERT_TRUE(by_id.count("-10:0") && by_id.count("-10:1") && by_id.count("-11:0") && by_id.count("12:0"));
  EXPECT_EQ(r.highway_ways_read, 4);  // -50 is deleted: not read
  EXPECT_EQ(r.ways_kept, 3);
  EXPECT_EQ(r.ways_missing_nodes, 1);  // -51
  EXPECT_EQ(r.ways_without_segment, 1);
  EXPECT_EQ(r.segments_skipped_missing_nodes, 1);
  EXPECT_EQ(r.segments, 4);
  EXPECT_EQ(r.road_nodes, 5);
  EXPECT_EQ(r.junctions, 2);  // -102 (ways -10, -11) and -103 (ways -10, 12)

  const auto& a1 = *by_id["-10:1"];
  EXPECT_EQ(a1.way_id, -10);
  EXPECT_EQ(a1.index_in_way, 1);
  EXPECT_EQ(a1.name, "New Street");
  EXPECT_EQ(map.nodes[a1.from_node].osm_id, -102);
  EXPECT_EQ(map.nodes[a1.to_node].osm_id, -103);
  EXPECT_NEAR(a1.length_m, 69.4, 0.3);  // 0.001 deg of longitude at 51.5 N
  // Nodes 5 and -5 are different nodes: -11 goes north to -5, 12 goes south to 5.
  const auto& b0 = *by_id["-11:0"];
  const auto& c0 = *by_id["12:0"];
  EXPECT_TRUE(b0.oneway);
  EXPECT_EQ(map.nodes[b0.to_node].osm_id, -5);
  EXPECT_EQ(map.nodes[c0.from_node].osm_id, -103);
  EXPECT_EQ(map.nodes[c0.to_node].osm_id, 5);
  EXPECT_NEAR(map.nodes[b0.to_node].en_m.y() - map.nodes[c0.to_node].en_m.y(), 222.4, 0.5);
  EXPECT_EQ(c0.to_node == b0.to_node, false);
  EXPECT_EQ(map.segments_at_node[a1.from_node].size(), 3u);  // -10:0, -10:1, -11:0

  EXPECT_EQ(r.buildings_read, 2);
  EXPECT_EQ(r.buildings_kept, 2);
  EXPECT_EQ(r.footprints, 2);
  EXPECT_EQ(r.inner_rings_ignored, 1);
  EXPECT_EQ(r.dropped_missing_members, 0);
  EXPECT_EQ(r.dropped_assembly_failed, 0);
  EXPECT_EQ(r.height_from_levels, 1);
  EXPECT_EQ(r.height_from_tag, 1);
  std::map<std::int64_t, const urbantoll::map::Building*> b;
  for (const auto& x : map.buildings) b[x.id] = &x;
  ASSERT_TRUE(b.count(-20) && b.count(-30));
  EXPECT_DOUBLE_EQ(b[-20]->height_m, 12.0);
  EXPECT_EQ(b[-20]->height_source, HeightSource::BuildingLevels);
  EXPECT_DOUBLE_EQ(b[-30]->height_m, 15.0);
  EXPECT_EQ(b[-30]->height_source, HeightSource::TagHeight);

  // Dropped objects are counted: the deleted way -50 and node -160.
  EXPECT_EQ(r.deleted_skipped, 2);
  EXPECT_EQ(r.outer_rings_dropped, 0);
  EXPECT_NE(r.to_string().find("deleted objects skipped 2"), std::string::npos) << r.to_string();
}

// Ids in any order are read: the JOSM file above lists way 12 before the new ways -20 ... -51; here
// nodes -2, -3, -1 follow neither libosmium's order (negative by absolute value, then positive) nor
// the signed order, and ways -7, -6 only the signed one. A history or change file (one id twice) is
// refused with the id.
TEST(MapOsmNegativeIds, AnyOrderReadDuplicateIdRefused) {
  const char* kTwice = R"(<?xml version='1.0' encoding='UTF-8'?>
<osm version='0.6' generator='JOSM'>
  <node id='-2' lat='51.5' lon='-0.100' />
  <node id='-3' lat='51.5' lon='-0.099' />
  <node id='-1' lat='51.5' lon='-0.098' />
  <way id='-7'><nd ref='-2' /><nd ref='-3' /><tag k='highway' v='residential' /></way>
  <way id='-6'><nd ref='-3' /><nd ref='-1' /><tag k='highway' v='residential' /></way>
  <way id='-7'><nd ref='-1' /><nd ref='-2' /><tag k='highway' v='residential' /></way>
</osm>
)";
  const auto path = std::filesystem::temp_directory_path() / "urbantoll_map_test_twice.osm";
  std::ofstream(path) << kTwice;
  try {
    (void)load_osm(path.string());
    FAIL() << "no error for a way id given twice";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("way id -7 appears twice"), std::string::npos) << e.what();
  }
  std::ofstream(path) << std::string(kTwice).replace(std::string(kTwice).rfind("'-7'"), 4, "'-5'");
  const CityMap map = load_osm(path.string());
  EXPECT_EQ(map.segments.size(), 3u);
  EXPECT_EQ(map.nodes.size(), 3u);
}

}  // namespace
