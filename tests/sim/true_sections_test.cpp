// Tests of a scene's true street sections: the canyon exactly, the paper sites against their
// streets' facade widths and height ranges, P against the traffic model's lanes, the cutting of a
// segment where heights change, and sections.geojson written by the run writer.
#include "sim/scene/true_sections.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "sim/output/run_writer.hpp"
#include "sim/scene/scene.hpp"
#include "sim/scene/street_layout.hpp"
#include "sim/traffic/route.hpp"
#include "sim/traffic/vehicle_motion.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::sim {
namespace {

const double kAntennaM = TrafficOptions{}.antenna_height_m;

trench::SectionSet sections_of(const std::string& scene, map::CityMap* map_out = nullptr,
                               const TrafficOptions& traffic = {}) {
  SceneStreets streets;
  const map::CityMap m = make_scene(scene, nullptr, 1, &streets);
  EXPECT_EQ(streets.facade_width_m.size(), m.segments.size());
  auto set = true_sections(m, streets, traffic);
  if (map_out != nullptr) *map_out = m;
  return set;
}

// The sections of each segment cover it from -> to, one after the other, in segment order.
void expect_cover(const map::CityMap& m, const trench::SectionSet& set) {
  std::size_t i = 0;
  for (const auto& seg : m.segments) {
    SCOPED_TRACE(seg.id);
    const Eigen::Vector2d a = m.nodes[seg.from_node].en_m, b = m.nodes[seg.to_node].en_m;
    const double az = std::atan2((b - a).x(), (b - a).y());
    ASSERT_LT(i, set.sections.size());
    Eigen::Vector2d at = a;
    do {
      const auto& r = set.sections[i];
      ASSERT_EQ(r.segment, seg.id);
      ASSERT_EQ(r.line_en_m.size(), 2u);
      EXPECT_EQ(r.line_en_m[0], at);
      EXPECT_GT((r.line_en_m[1] - r.line_en_m[0]).norm(), 0.0);
      EXPECT_NEAR(std::remainder(r.model.azimuth_rad - az, 2.0 * std::numbers::pi), 0.0, 1e-9);
      EXPECT_EQ(r.model.index, i);
      EXPECT_EQ(r.origin, trench::SectionOrigin::Truth);
      EXPECT_EQ(r.antenna_height_m, kAntennaM);
      EXPECT_LE(r.model.lateral_min_p, r.model.lateral_p);
      EXPECT_LE(r.model.lateral_p, r.model.lateral_max_p);
      EXPECT_GE(r.model.lateral_min_p, 0.0);
      EXPECT_LE(r.model.lateral_max_p, 1.0);
      EXPECT_EQ(r.model.width_sigma_m, 0.0);
      EXPECT_FALSE(r.model.height_guessed);
      at = r.line_en_m[1];
      ++i;
    } while (i < set.sections.size() && set.sections[i].segment == seg.id);
    EXPECT_EQ(at, b);
  }
  EXPECT_EQ(i, set.sections.size());
}

TEST(SimTrueSections, CanyonIsExact) {
  map::CityMap m;
  const auto set = sections_of("canyon:20,30,400", &m);
  expect_cover(m, set);
  ASSERT_EQ(set.sections.size(), 8u);  // one per segment: one height everywhere
  EXPECT_EQ(set.origin.lat_rad, m.origin.lat_rad);
  // Carriageway 20 - 2 x 3 = 14 m, 4 lanes, 2 eastwards at 1.75 and 5.25 m right of the centre line.
  for (std::size_t k = 0; k < 8; ++k) {
    const auto& r = set.sections[k];
    EXPECT_EQ(r.segment, "canyon:" + std::to_string(k));
    EXPECT_EQ(r.model.width_m, 20.0);
    EXPECT_EQ(r.model.height_left_m, 30.0 - kAntennaM);
    EXPECT_EQ(r.model.height_right_m, 30.0 - kAntennaM);
    EXPECT_EQ(r.model.height_sigma_m, 0.0);
    EXPECT_DOUBLE_EQ(r.model.lateral_p, 0.5 + 3.5 / 20.0);
    EXPECT_DOUBLE_EQ(r.model.lateral_min_p, 0.15);
    EXPECT_DOUBLE_EQ(r.model.lateral_max_p, 0.85);
    EXPECT_NEAR(r.model.lateral_sigma_p, std::sqrt(1.75 * 1.75 + 0.3 * 0.3 / 6.0) / 20.0, 1e-15);
    EXPECT_NEAR(r.model.azimuth_rad, std::numbers::pi / 2.0, 1e-12);
    EXPECT_NEAR((r.line_en_m[1] - r.line_en_m[0]).norm(), 50.0, 1e-9);
  }
  // Another canyon: north-south, W 16, H 12, only the facade width and height change.
  const auto other = sections_of("canyon:16,12,300,0,60,10,8");
  ASSERT_EQ(other.sections.size(), 6u);
  for (const auto& r : other.sections) {
    EXPECT_EQ(r.model.width_m, 16.0);
    EXPECT_EQ(r.model.height_left_m, 12.0 - kAntennaM);
    EXPECT_EQ(r.model.height_right_m, 12.0 - kAntennaM);
    EXPECT_NEAR(r.model.azimuth_rad, 0.0, 1e-12);
  }
}

struct Site {
  std::string name;
  double height_min_m, height_max_m;
  std::map<std::string, double> widths;  // street name -> facade width (docs/sim-scenes.md)
};

class SimTrueSectionsSite : public ::testing::TestWithParam<Site> {};

TEST_P(SimTrueSectionsSite, WidthsAreTheStreetsAndHeightsInRange) {
  const Site& site = GetParam();
  map::CityMap m;
  const auto set = sections_of(site.name, &m);
  expect_cover(m, set);
  std::map<std::string, const map::RoadSegment*> by_id;
  for (const auto& s : m.segments) by_id[s.id] = &s;
  for (const auto& r : set.sections) {
    SCOPED_TRACE(r.segment);
    const map::RoadSegment& seg = *by_id.at(r.segment);
    ASSERT_EQ(site.widths.count(seg.name), 1u) << seg.name;
    EXPECT_EQ(r.model.width_m, site.widths.at(seg.name));
    for (const double h : {r.model.height_left_m, r.model.height_right_m}) {
      EXPECT_GE(h, site.height_min_m - kAntennaM);  // every side of every section is built
      EXPECT_LT(h, site.height_max_m - kAntennaM);
    }
    EXPECT_LE(r.model.height_sigma_m, 0.5 * (site.height_max_m - site.height_min_m));
  }
  EXPECT_GE(set.sections.size(), m.segments.size());
}

INSTANTIATE_TEST_SUITE_P(Scene, SimTrueSectionsSite,
                         ::testing::Values(Site{"nantes",
                                                6.0,
                                                10.0,
                                                {{"Nantes E-W 0", 10.0},
                                                 {"Nantes E-W 1", 10.0},
                                                 {"Nantes E-W 2", 10.0},
                                                 {"Nantes N-S 0", 10.0},
                                                 {"Nantes N-S 1", 10.0},
                                                 {"Nantes N-S 2", 10.0},
                                                 {"Nantes N-S 3", 10.0}}},
                                           Site{"paris-xii",
                                                15.0,
                                                24.0,
                                                {{"Paris XII street S", 12.0},
                                                 {"Paris XII avenue", 24.0},
                                                 {"Paris XII street N", 12.0},
                                                 {"Paris XII cross 0", 14.0},
                                                 {"Paris XII cross 1", 12.0},
                                                 {"Paris XII cross 2", 16.0},
                                                 {"Paris XII cross 3", 12.0}}},
                                           Site{"grands-boulevards",
                                                20.0,
                                                25.0,
                                                {{"Rue (south)", 12.0},
                                                 {"Boulevard", 30.0},
                                                 {"Rue (north)", 12.0},
                                                 {"Cross 0", 12.0},
                                                 {"Cross 1", 14.0},
                                                 {"Cross 2", 12.0},
                                                 {"Cross 3", 14.0}}},
                                           Site{"toulouse",
                                                15.0,
                                                20.0,
                                                {{"Rue S", 8.0},
                                                 {"Rue 1", 7.0},
                                                 {"Rue principale", 14.0},
                                                 {"Rue 3", 8.0},
                                                 {"Rue N", 9.0},
                                                 {"Rue W", 9.0},
                                                 {"Rue A", 7.0},
                                                 {"Rue B", 8.0},
                                                 {"Rue C", 7.0},
                                                 {"Rue E", 9.0}}}),
                         [](const ::testing::TestParamInfo<Site>& i) {
                           std::string n = i.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(SimTrueSections, GridCoversEverySegment) {
  map::CityMap m;
  const auto set = sections_of("grid", &m);
  expect_cover(m, set);
  for (const auto& r : set.sections) {
    EXPECT_EQ(r.model.width_m, 15.0);
    for (const double h : {r.model.height_left_m, r.model.height_right_m}) {
      EXPECT_GE(h, 15.0 - kAntennaM);
      EXPECT_LT(h, 25.0 - kAntennaM);
    }
  }
}

TEST(SimTrueSections, LateralPositionIsTheTrafficModelsLanes) {
  // Without the weave, every vehicle drives on a lane centre: P x W - W/2 is their mean, P_sigma x W
  // their spread, P_min / P_max the carriageway's edges around them.
  TrafficOptions traffic;
  traffic.lateral_wander_max_m = 0.0;
  for (const std::string scene : {"canyon:20,30,400", "toulouse", "grands-boulevards", "canyon:8,10,100"}) {
    map::CityMap m;
    const auto set = sections_of(scene, &m, traffic);
    for (std::size_t i = 0; i < set.sections.size(); i += 7) {
      const auto& r = set.sections[i];
      SCOPED_TRACE(scene + " " + r.segment);
      std::uint32_t seg = 0;
      while (m.segments[seg].id != r.segment) ++seg;
      std::set<double> lanes;
      for (std::uint64_t seed = 1; seed <= 48; ++seed) {
        const VehicleMotion v(m, {DirectedSegment{seg, true}}, traffic, seed);
        lanes.insert(v.state().lateral_m);
      }
      const double w = r.model.width_m;
      double mean = 0.0, var = 0.0;
      for (const double l : lanes) mean += l / static_cast<double>(lanes.size());
      for (const double l : lanes) var += (l - mean) * (l - mean) / static_cast<double>(lanes.size());
      EXPECT_NEAR(r.model.lateral_p * w - 0.5 * w, mean, 1e-9);
      EXPECT_NEAR(r.model.lateral_sigma_p * w, std::sqrt(var), 1e-9);
      EXPECT_GT(*lanes.begin(), r.model.lateral_min_p * w - 0.5 * w);
      EXPECT_LT(*lanes.rbegin(), r.model.lateral_max_p * w - 0.5 * w);
      EXPECT_NEAR((r.model.lateral_max_p - r.model.lateral_min_p) * w, m.segments[seg].width_m, 1e-9);
    }
  }
}

// One 100 m segment eastwards in a 10 m street; buildings given as (from, to, height) along it.
map::CityMap street_with(const std::vector<std::array<double, 3>>& left,
                         const std::vector<std::array<double, 3>>& right) {
  map::CityMap m;
  m.origin = gnss::Geodetic{0.85, 0.04, 50.0};
  m.nodes = {{0, {0.0, 0.0}}, {0, {100.0, 0.0}}};
  map::RoadSegment s;
  s.id = "s:0";
  s.from_node = 0;
  s.to_node = 1;
  s.length_m = 100.0;
  s.width_m = carriageway_width_m(10.0);
  s.lanes = lanes_for(s.width_m);
  m.segments.push_back(s);
  std::int64_t id = 1;
  for (const auto& b : left)
    m.buildings.push_back(
        rectangle_building(id++, b[0], 5.0, b[1], 15.0, b[2], 90.0 * std::numbers::pi / 180.0));
  for (const auto& b : right)
    m.buildings.push_back(
        rectangle_building(id++, b[0], -15.0, b[1], -5.0, b[2], 90.0 * std::numbers::pi / 180.0));
  // A building on the far side of the left row, its back edge not on a facade line.
  m.buildings.push_back(
      rectangle_building(id++, 0.0, 16.0, 100.0, 30.0, 99.0, 90.0 * std::numbers::pi / 180.0));
  return m;
}

TEST(SimTrueSections, CutWhereHeightsChangeAndGapsLeftOut) {
  const SceneStreets streets{{10.0}};
  // Left: 10 m then 30 m high; right: one 20 m building; cut at 50 m.
  auto set =
      true_sections(street_with({{-5.0, 50.0, 10.0}, {50.0, 120.0, 30.0}}, {{0.0, 100.0, 20.0}}), streets);
  ASSERT_EQ(set.sections.size(), 2u);
  EXPECT_EQ(set.sections[0].model.height_left_m, 10.0 - kAntennaM);
  EXPECT_EQ(set.sections[1].model.height_left_m, 30.0 - kAntennaM);
  EXPECT_EQ(set.sections[0].model.height_right_m, 20.0 - kAntennaM);
  EXPECT_EQ(set.sections[1].model.height_right_m, 20.0 - kAntennaM);
  EXPECT_NEAR(set.sections[0].line_en_m[1].x(), 50.0, 1e-9);
  EXPECT_EQ(set.sections[0].line_en_m[1], set.sections[1].line_en_m[0]);
  EXPECT_EQ(set.sections[0].model.height_sigma_m, 0.0);
  // The same step 5 m before the end: no 5 m section, one mean (95 x 10 + 5 x 30) / 100.
  set = true_sections(street_with({{0.0, 95.0, 10.0}, {95.0, 100.0, 30.0}}, {{0.0, 100.0, 20.0}}), streets);
  ASSERT_EQ(set.sections.size(), 1u);
  EXPECT_NEAR(set.sections[0].model.height_left_m, 11.0 - kAntennaM, 1e-12);
  // sigma: sqrt((95 x 1 + 5 x 19^2) / 200) over both sides' 200 m of facade.
  EXPECT_NEAR(set.sections[0].model.height_sigma_m, std::sqrt((95.0 * 1.0 + 5.0 * 361.0) / 200.0), 1e-12);
  // Small steps stay one section; gaps are left out of the mean; a side with nothing is open.
  set = true_sections(street_with({{0.0, 40.0, 20.0}, {60.0, 100.0, 24.0}}, {}), streets);
  ASSERT_EQ(set.sections.size(), 1u);
  EXPECT_NEAR(set.sections[0].model.height_left_m, 22.0 - kAntennaM, 1e-12);
  EXPECT_EQ(set.sections[0].model.height_right_m, 0.0);
  // Lower than the antenna: 0.
  set = true_sections(street_with({{0.0, 100.0, 1.0}}, {{0.0, 100.0, 3.0}}), streets);
  EXPECT_EQ(set.sections[0].model.height_left_m, 0.0);
  EXPECT_EQ(set.sections[0].model.height_right_m, 3.0 - kAntennaM);
  // Bad street data.
  EXPECT_THROW((void)true_sections(street_with({}, {}), SceneStreets{}), std::invalid_argument);
  EXPECT_THROW((void)true_sections(street_with({}, {}), SceneStreets{{0.0}}), std::invalid_argument);
}

TEST(SimTrueSections, RunWriterWritesSectionsGeoJson) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("sim_true_sections_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  map::CityMap m;
  RunWriterOptions wo;
  wo.dir = dir;
  wo.sections = sections_of("grands-boulevards", &m);
  {
    RunWriter writer(wo, m, {});
    writer.finish();
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "sections.geojson"));
  const auto back = trench::read_sections_geojson((dir / "sections.geojson").string(), &m.origin);
  ASSERT_EQ(back.sections.size(), wo.sections->sections.size());
  for (std::size_t i = 0; i < back.sections.size(); ++i) {
    const auto& a = wo.sections->sections[i];
    const auto& b = back.sections[i];
    EXPECT_EQ(a.segment, b.segment);
    EXPECT_NEAR(a.model.width_m, b.model.width_m, 1e-9);
    EXPECT_NEAR(a.model.height_left_m, b.model.height_left_m, 1e-9);
    EXPECT_NEAR(a.model.lateral_p, b.model.lateral_p, 1e-9);
    EXPECT_LT((a.line_en_m[0] - b.line_en_m[0]).norm(), 1e-6);
    EXPECT_EQ(b.origin, trench::SectionOrigin::Truth);
  }
  // Without sections (an OSM city), no file.
  std::filesystem::remove_all(dir);
  RunWriterOptions none;
  none.dir = dir;
  {
    RunWriter writer(none, m, {});
    writer.finish();
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "roads.geojson"));
  EXPECT_FALSE(std::filesystem::exists(dir / "sections.geojson"));
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace urbantoll::sim
