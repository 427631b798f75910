// Tests of the simulator's traffic: routes keep one-way rules and connectivity, given routes are
// checked, vehicles keep their speed limits and lanes, stop at junctions, and move continuously.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "sim/traffic/route.hpp"
#include "sim/traffic/vehicle_motion.hpp"
#include "sim_test_maps.hpp"

namespace urbantoll::sim {
namespace {

/// A plus-shaped junction: centre node 0, arms east (1), north (2), west (3), south (4), 200 m
/// each; the east arm is one-way towards the centre.
map::CityMap plus_junction() {
  map::CityMap m;
  m.origin = gnss::Geodetic{0.85, 0.04, 50.0};
  m.nodes = {{0, {0, 0}}, {0, {200, 0}}, {0, {0, 200}}, {0, {-200, 0}}, {0, {0, -200}}};
  const char* ids[4] = {"arm:e", "arm:n", "arm:w", "arm:s"};
  for (std::uint32_t k = 0; k < 4; ++k) {
    map::RoadSegment s;
    s.id = ids[k];
    s.from_node = k + 1;
    s.to_node = 0;
    s.length_m = 200;
    s.width_m = 10;
    s.lanes = 2;
    s.oneway = k == 0;
    s.highway = "residential";
    m.segments.push_back(s);
  }
  m.segments_at_node = {{0, 1, 2, 3}, {0}, {1}, {2}, {3}};
  return m;
}

TEST(SimTraffic, RandomRoutesAreConnectedAndKeepOneWays) {
  const map::CityMap m = plus_junction();
  for (std::uint64_t seed = 1; seed <= 200; ++seed) {
    Random rng(seed);
    const auto route = random_route(m, 3000.0, rng);
    ASSERT_FALSE(route.empty());
    for (std::size_t k = 0; k < route.size(); ++k) {
      const auto& s = m.segments[route[k].segment];
      if (s.oneway) {
        EXPECT_TRUE(route[k].forward) << "seed " << seed;
      }
      if (k > 0) {
        EXPECT_EQ(entry_node(m, route[k]), exit_node(m, route[k - 1])) << "seed " << seed;
      }
      // No U-turn at the junction (only at the dead ends of the arms).
      if (k > 0 && route[k].segment == route[k - 1].segment) {
        EXPECT_NE(exit_node(m, route[k - 1]), 0u);
      }
    }
  }
  EXPECT_THROW(
      [] {
        map::CityMap empty;
        Random r(1);
        random_route(empty, 10, r);
      }(),
      std::invalid_argument);
}

TEST(SimTraffic, GivenRoutesAreChecked) {
  const map::CityMap m = plus_junction();
  const std::vector<std::string> ok = {"arm:e", "arm:n", "arm:n", "arm:w"};
  const auto r = route_from_ids(m, ok);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_TRUE(r[0].forward);
  EXPECT_FALSE(r[1].forward);  // out of the centre to the north end
  EXPECT_TRUE(r[2].forward);   // back
  EXPECT_FALSE(r[3].forward);
  const std::vector<std::string> wrong_way = {"arm:n", "arm:e"};  // into the one-way against it
  EXPECT_THROW(route_from_ids(m, wrong_way), std::invalid_argument);
  const std::vector<std::string> unknown = {"arm:n", "arm:x"};
  EXPECT_THROW(route_from_ids(m, unknown), std::invalid_argument);
  const map::CityMap loop = testing::square_loop();
  const std::vector<std::string> apart = {"loop:0", "loop:2"};
  EXPECT_THROW(route_from_ids(loop, apart), std::invalid_argument);
}

TEST(SimTraffic, SpeedLanesStopsAndContinuity) {
  const map::CityMap m = plus_junction();
  TrafficOptions o;
  o.stop_probability = 1.0;  // always stop at the junction
  const std::vector<std::string> ids = {"arm:e", "arm:n"};
  VehicleMotion v(m, route_from_ids(m, ids), o, 99);
  const double cruise = cruise_speed_mps("residential") * o.speed_factor_max;
  VehicleState prev = v.state();
  bool stopped_at_centre = false, reached_north = false;
  double max_speed = 0;
  for (int i = 0; i < 1200; ++i) {
    v.advance(0.1);
    const VehicleState s = v.state();
    max_speed = std::max(max_speed, s.speed_mps);
    // Continuous: never more than the distance the speed allows (plus the weave).
    EXPECT_LT((s.enu_m - prev.enu_m).norm(), 0.1 * cruise + 0.05) << i;
    EXPECT_NEAR(s.enu_m.z(), o.antenna_height_m, 1e-12);
    // In the right half of the carriageway (two-way arm: right of the centre line), inside it.
    const auto& seg = m.segments[s.segment];
    EXPECT_LE(std::abs(s.lateral_m), seg.width_m / 2 + 1e-9);
    if (s.segment == 1) {  // north arm, driven from the centre (to -> from): right = east side
      if (s.enu_m.y() > 20) {
        EXPECT_GT(s.enu_m.x(), 0.0);
      }
      if (s.enu_m.y() > 150) reached_north = true;
    }
    if (s.stopped && s.enu_m.head<2>().norm() < 8.0) stopped_at_centre = true;
    prev = s;
  }
  EXPECT_LE(max_speed, cruise + 1e-9);
  EXPECT_GT(max_speed, 0.7 * cruise);
  EXPECT_TRUE(stopped_at_centre);
  EXPECT_TRUE(reached_north);
  EXPECT_TRUE(v.state().stopped);  // parked at the end of its route
}

TEST(SimTraffic, SameSeedSameDrive) {
  const map::CityMap m = testing::square_loop();
  Random r1(5), r2(5);
  VehicleMotion a(m, random_route(m, 5000, r1), TrafficOptions{}, 11);
  VehicleMotion b(m, random_route(m, 5000, r2), TrafficOptions{}, 11);
  for (int i = 0; i < 300; ++i) {
    a.advance(1.0 / 3.0);
    b.advance(1.0 / 3.0);
    ASSERT_EQ(a.state().enu_m, b.state().enu_m);
  }
  EXPECT_GT(a.distance_m(), 500.0);
}

}  // namespace
}  // namespace urbantoll::sim
