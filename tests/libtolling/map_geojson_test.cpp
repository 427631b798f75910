// Tests of the GeoJSON exchange: reading building footprints with heights, writing roads and
// buildings, the write -> read round trip on a real OSM import, and malformed input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "tolling/map/footprint.hpp"
#include "tolling/map/geojson.hpp"
#include "tolling/map/osm_import.hpp"

namespace {

using urbantoll::gnss::Geodetic;
using urbantoll::map::HeightSource;
using urbantoll::map::parse_geojson_buildings;

constexpr double kDeg = std::numbers::pi / 180.0;
const Geodetic kOrigin{48.0 * kDeg, 2.0 * kDeg, 50.0};

TEST(MapGeoJson, ReadsPolygonsMultiPolygonsAndHeights) {
  const std::string text = R"({"type": "FeatureCollection", "features": [
    {"type": "Feature", "id": 7, "properties": {"height": 12.5},
     "geometry": {"type": "Polygon", "coordinates": [[[2.0, 48.0], [2.0002, 48.0], [2.0002, 48.0002], [2.0, 48.0002], [2.0, 48.0]]]}},
    {"type": "Feature", "properties": {"id": 8, "building:levels": "4"},
     "geometry": {"type": "Polygon", "coordinates": [[[2.001, 48.0], [2.001, 48.0002], [2.0012, 48.0002], [2.0012, 48.0], [2.001, 48.0]],
                                                     [[2.0105, 48.0005], [2.0106, 48.0005], [2.0106, 48.0006], [2.0105, 48.0005]]]}},
    {"type": "Feature", "properties": {"height": "21 m"},
     "geometry": {"type": "MultiPolygon", "coordinates": [
       [[[2.002, 48.0], [2.0022, 48.0], [2.0022, 48.0002], [2.002, 48.0]]],
       [[[2.003, 48.0], [2.0032, 48.0], [2.0032, 48.0002], [2.003, 48.0]]]]}},
    {"type": "Feature", "properties": {"levels": 3},
     "geometry": {"type": "Polygon", "coordinates": [[[2.004, 48.0], [2.0042, 48.0], [2.0042, 48.0002], [2.004, 48.0]]]}},
    {"type": "Feature", "properties": {},
     "geometry": {"type": "Polygon", "coordinates": [[[2.005, 48.0], [2.0052, 48.0], [2.0052, 48.0002], [2.005, 48.0]]]}},
    {"type": "Feature", "properties": {"height": 5}, "geometry": {"type": "Point", "coordinates": [2.0, 48.0]}},
    {"type": "Feature", "properties": {"height": 5}, "geometry": null}
  ]})";
  urbantoll::map::GeoJsonReadReport r;
  const auto b = parse_geojson_buildings(text, kOrigin, {}, &r);
  EXPECT_EQ(r.features, 7);
  EXPECT_EQ(r.skipped_not_polygon, 2);
  EXPECT_EQ(r.inner_rings_ignored, 1);
  ASSERT_EQ(b.size(), 6u);
  EXPECT_EQ(b[0].id, 7);
  EXPECT_DOUBLE_EQ(b[0].height_m, 12.5);
  EXPECT_EQ(b[0].height_source, HeightSource::TagHeight);
  EXPECT_NEAR(b[0].footprint_en_m[0].norm(), 0.0, 1e-6);  // first vertex is the origin
  EXPECT_EQ(b[0].footprint_en_m.size(), 4u);              // not closed
  EXPECT_NEAR(urbantoll::map::signed_area_m2(b[0].footprint_en_m), 14.9 * 22.24, 3.0);
  EXPECT_EQ(b[1].id, 8);
  EXPECT_DOUBLE_EQ(b[1].height_m, 12.0);
  EXPECT_EQ(b[1].height_source, HeightSource::BuildingLevels);
  EXPECT_GT(urbantoll::map::signed_area_m2(b[1].footprint_en_m), 0.0);  // given clockwise, now CCW
  EXPECT_EQ(b[2].id, 3);                                                // no id: 1-based feature index
  EXPECT_EQ(b[3].id, 3);
  EXPECT_DOUBLE_EQ(b[2].height_m, 21.0);
  EXPECT_DOUBLE_EQ(b[4].height_m, 9.0);
  EXPECT_DOUBLE_EQ(b[5].height_m, 10.0);
  EXPECT_EQ(b[5].height_source, HeightSource::CityDefault);
}

TEST(MapGeoJson, RoundTripOfImportedBuildingsWithin1mm) {
  urbantoll::map::OsmImportOptions o;
  const auto map = urbantoll::map::load_osm(
      std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm", o);
  ASSERT_GT(map.buildings.size(), 100u);
  const auto path = (std::filesystem::temp_directory_path() / "urbantoll_map_buildings.geojson").string();
  urbantoll::map::write_buildings_geojson(map, path);
  const auto back = urbantoll::map::read_geojson_buildings(path, map.origin);
  ASSERT_EQ(back.size(), map.buildings.size());
  double worst_m = 0.0;
  for (std::size_t i = 0; i < back.size(); ++i) {
    const auto& a = map.buildings[i];
    const auto& b = back[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_DOUBLE_EQ(a.height_m, b.height_m);
    EXPECT_EQ(a.height_source, b.height_source);
    ASSERT_EQ(a.footprint_en_m.size(), b.footprint_en_m.size()) << a.id;
    for (std::size_t k = 0; k < a.footprint_en_m.size(); ++k) {
      worst_m = std::max(worst_m, (a.footprint_en_m[k] - b.footprint_en_m[k]).norm());
    }
  }
  EXPECT_LT(worst_m, 1e-3);
}

TEST(MapGeoJson, RoadsAreLineStringsWithProperties) {
  const auto map =
      urbantoll::map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-berlin-neukoelln/neukolln.osm");
  const auto j = nlohmann::json::parse(urbantoll::map::roads_to_geojson(map));
  EXPECT_EQ(j.at("type"), "FeatureCollection");
  ASSERT_EQ(j.at("features").size(), map.segments.size());
  const auto& f = j.at("features")[0];
  const auto& s = map.segments[0];
  EXPECT_EQ(f.at("geometry").at("type"), "LineString");
  EXPECT_EQ(f.at("properties").at("id"), s.id);
  EXPECT_EQ(f.at("properties").at("way_id"), s.way_id);
  EXPECT_EQ(f.at("properties").at("highway"), s.highway);
  EXPECT_EQ(f.at("properties").at("oneway"), s.oneway);
  EXPECT_EQ(f.at("properties").at("lanes"), s.lanes);
  EXPECT_DOUBLE_EQ(f.at("properties").at("width_m").get<double>(), s.width_m);
  // The line's ends, back in the local frame, are the segment's nodes.
  const auto& c = f.at("geometry").at("coordinates");
  const std::string one = std::string(R"({"type":"Polygon","coordinates":[[)") + c[0].dump() + "," +
                          c[1].dump() + ",[" + std::to_string(c[1][0].get<double>() + 0.001) + "," +
                          c[1][1].dump() + "]," + c[0].dump() + "]]}";
  const auto tri = parse_geojson_buildings(one, map.origin);
  ASSERT_EQ(tri.size(), 1u);
  bool found_from = false, found_to = false;
  for (const auto& p : tri[0].footprint_en_m) {
    found_from = found_from || (p - map.nodes[s.from_node].en_m).norm() < 1e-3;
    found_to = found_to || (p - map.nodes[s.to_node].en_m).norm() < 1e-3;
  }
  EXPECT_TRUE(found_from);
  EXPECT_TRUE(found_to);
}

TEST(MapGeoJson, BrokenInputIsAClearError) {
  auto message = [](const std::string& text) {
    try {
      (void)parse_geojson_buildings(text, kOrigin);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(R"({"type": "FeatureCollection", "features": [)").find("not valid JSON"),
            std::string::npos);
  EXPECT_NE(message(R"([1, 2])").find("not a JSON object"), std::string::npos);
  EXPECT_NE(message(R"({"type": "FeatureCollection"})").find("features"), std::string::npos);
  EXPECT_NE(message(R"({"type": "Topology"})").find("Topology"), std::string::npos);
  EXPECT_NE(message(R"({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}}]})")
                .find("geometry"),
            std::string::npos);
  EXPECT_NE(message(R"({"type": "Polygon", "coordinates": [[[2.0, 48.0], [2.1, 48.0], [2.0, 48.0]]]})")
                .find("4 positions"),
            std::string::npos);
  EXPECT_NE(
      message(R"({"type": "Polygon", "coordinates": [[[2.0, 48.0], ["a", 48.0], [2.1, 48.1], [2.0, 48.0]]]})")
          .find("position 1"),
      std::string::npos);
  EXPECT_NE(
      message(R"({"type": "Polygon", "coordinates": [[[2.0, 98.0], [2.1, 48.0], [2.1, 48.1], [2.0, 98.0]]]})")
          .find("lon/lat range"),
      std::string::npos);
  EXPECT_THROW((void)urbantoll::map::read_geojson_buildings("/nonexistent/x.geojson", kOrigin),
               std::runtime_error);
}

}  // namespace
