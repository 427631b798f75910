// Tests of the simulator's traffic: routes keep one-way rules and connectivity, given routes are
// checked, vehicles keep their speed limits and lanes, stop at junctions, and move continuously;
// the road a vehicle drove (its route pieces) is the road its positions moved along.
#include <gtest/gtest.h>

#include <algorithm>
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

/// The distance a vehicle's positions move along the road, measured from its states alone, taken
/// at every integration step: each position is projected onto its segment's centre line (clamped
/// to it); consecutive positions on one segment in the same direction of travel (the velocity's
/// sign along the segment) are that far apart, a reversal on one segment turns at the end it was
/// heading to (U-turns only at dead ends), a segment change passes through the shared node.
struct AlongRoad {
  const map::CityMap* m;
  bool have = false;
  std::uint32_t seg = 0;
  double s = 0.0;
  int dir = 0;
  double distance_m = 0.0;
  double first_s = 0.0;

  Eigen::Vector2d unit(std::uint32_t k) const {
    const auto& g = m->segments[k];
    return (m->nodes[g.to_node].en_m - m->nodes[g.from_node].en_m).normalized();
  }
  double project(const VehicleState& st) const {
    const auto& g = m->segments[st.segment];
    const double a = (st.enu_m.head<2>() - m->nodes[g.from_node].en_m).dot(unit(st.segment));
    return std::clamp(a, 0.0, g.length_m);
  }
  double node_along(std::uint32_t k, std::uint32_t node) const {
    return m->segments[k].to_node == node ? m->segments[k].length_m : 0.0;
  }
  void add(const VehicleState& st) {
    const double a = project(st);
    const double v = st.velocity_enu_mps.head<2>().dot(unit(st.segment));
    // Direction of travel along this segment (unknown while standing on a segment just entered).
    const int d = st.speed_mps > 0.0 ? (v > 0 ? 1 : -1) : (have && st.segment == seg ? dir : 0);
    if (!have) {
      have = true;
      first_s = a;
    } else if (st.segment == seg) {
      if (d != 0 && dir != 0 && d != dir) {
        const double end = dir > 0 ? m->segments[seg].length_m : 0.0;
        distance_m += std::abs(end - s) + std::abs(end - a);
      } else {
        distance_m += std::abs(a - s);
      }
    } else {
      const auto& p = m->segments[seg];
      const auto& q = m->segments[st.segment];
      const std::uint32_t node =
          (p.from_node == q.from_node || p.from_node == q.to_node) ? p.from_node : p.to_node;
      distance_m += std::abs(node_along(seg, node) - s) + std::abs(node_along(st.segment, node) - a);
    }
    seg = st.segment;
    s = a;
    dir = d;
  }
};

Eigen::Vector2d point_of(const map::CityMap& m, std::uint32_t k, double along) {
  const auto& g = m.segments[k];
  const Eigen::Vector2d a = m.nodes[g.from_node].en_m, b = m.nodes[g.to_node].en_m;
  return a + (b - a).normalized() * along;
}

double route_length(const std::vector<DrivenPiece>& pieces) {
  double l = 0;
  for (const auto& p : pieces) l += std::abs(p.to_m - p.from_m);
  return l;
}

/// Pieces in driving order, each starting where the previous ended (same point of the network),
/// times contiguous and increasing, directions as the along positions say, none merged away.
void expect_contiguous(const map::CityMap& m, const std::vector<DrivenPiece>& pieces,
                       const std::string& what) {
  ASSERT_FALSE(pieces.empty()) << what;
  for (std::size_t k = 0; k < pieces.size(); ++k) {
    const DrivenPiece& p = pieces[k];
    const double len = m.segments[p.segment].length_m;
    EXPECT_GE(std::min(p.from_m, p.to_m), 0.0) << what << " piece " << k;
    EXPECT_LE(std::max(p.from_m, p.to_m), len) << what << " piece " << k;
    EXPECT_TRUE(p.forward ? p.to_m >= p.from_m : p.to_m <= p.from_m) << what << " piece " << k;
    EXPECT_LE(p.start_s, p.end_s) << what << " piece " << k;
    if (k == 0) continue;
    const DrivenPiece& q = pieces[k - 1];
    EXPECT_FALSE(p.segment == q.segment && p.forward == q.forward) << what << ": unmerged at " << k;
    EXPECT_LT((point_of(m, p.segment, p.from_m) - point_of(m, q.segment, q.to_m)).norm(), 1e-9)
        << what << ": gap before piece " << k;
    EXPECT_DOUBLE_EQ(p.start_s, q.end_s) << what << " piece " << k;
    if (p.segment == q.segment) {  // a U-turn, at a dead end
      const auto& g = m.segments[p.segment];
      const std::uint32_t node = p.from_m == 0.0 ? g.from_node : g.to_node;
      EXPECT_EQ(m.segments_at_node[node].size(), 1u) << what << " piece " << k;
    }
  }
}

TEST(SimTraffic, DrivenRouteIsTheRoadTheVehicleMovedAlong) {
  // In at the one-way east arm, stop at the centre, out to the north dead end, U-turn, back
  // through the centre (stop), out west and park at its end.
  const map::CityMap m = plus_junction();
  TrafficOptions o;
  o.stop_probability = 1.0;
  const std::vector<std::string> ids = {"arm:e", "arm:n", "arm:n", "arm:w"};
  VehicleMotion v(m, route_from_ids(m, ids), o, 7);
  AlongRoad road{&m};
  road.add(v.state());
  for (int i = 0; i < 4000; ++i) {
    v.advance(o.step_s);
    road.add(v.state());
  }
  ASSERT_TRUE(v.state().stopped);
  const auto& r = v.driven();
  expect_contiguous(m, r, "plus");
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(m.segments[r[0].segment].id, "arm:e");
  EXPECT_TRUE(r[0].forward);
  EXPECT_NEAR(r[0].from_m, road.first_s, 1e-9);  // the exact start
  EXPECT_DOUBLE_EQ(r[0].to_m, 200.0);            // to the centre (arm:e's to node)
  // The U-turn: the north arm out (against it, to its from node, the dead end) and back.
  EXPECT_EQ(m.segments[r[1].segment].id, "arm:n");
  EXPECT_EQ(r[2].segment, r[1].segment);
  EXPECT_FALSE(r[1].forward);
  EXPECT_TRUE(r[2].forward);
  EXPECT_DOUBLE_EQ(r[1].from_m, 200.0);
  EXPECT_DOUBLE_EQ(r[1].to_m, 0.0);  // the turning point
  EXPECT_DOUBLE_EQ(r[2].from_m, 0.0);
  EXPECT_DOUBLE_EQ(r[2].to_m, 200.0);
  // Parked where the vehicle stands, at the west arm's end (its from node).
  EXPECT_EQ(m.segments[r[3].segment].id, "arm:w");
  EXPECT_NEAR(r[3].to_m, road.s, 1e-9);
  EXPECT_DOUBLE_EQ(r[3].to_m, 0.0);
  EXPECT_LT(r[3].end_s, v.time_s() - 1.0);  // parked before the end
  EXPECT_NEAR(route_length(r), road.distance_m, 0.01);
  EXPECT_NEAR(route_length(r), (200.0 - road.first_s) + 600.0, 1e-9);
}

TEST(SimTraffic, DrivenRouteOfRandomDrives) {
  // Random routes (corners cut and overrun by the lane offset, stops, U-turns at dead ends,
  // one-way rules), sampled at every integration step and at 1 Hz: the same route, whose length
  // is the distance the positions moved along the road.
  const map::CityMap maps[2] = {testing::square_loop(), plus_junction()};
  int uturns = 0;
  for (int mi = 0; mi < 2; ++mi) {
    const map::CityMap& m = maps[mi];
    for (std::uint64_t seed = 1; seed <= 12; ++seed) {
      const std::string what = "map " + std::to_string(mi) + " seed " + std::to_string(seed);
      Random r1(seed), r2(seed);
      TrafficOptions o;
      VehicleMotion fine(m, random_route(m, 2500, r1), o, seed * 31);
      VehicleMotion coarse(m, random_route(m, 2500, r2), o, seed * 31);
      AlongRoad road{&m};
      road.add(fine.state());
      for (int i = 0; i < 300; ++i) {
        for (int k = 0; k < 20; ++k) {
          fine.advance(o.step_s);
          road.add(fine.state());
        }
        coarse.advance(1.0);
      }
      const auto& a = fine.driven();
      expect_contiguous(m, a, what);
      EXPECT_NEAR(a.front().from_m, road.first_s, 1e-9) << what;
      EXPECT_NEAR(a.back().to_m, road.s, 1e-9) << what;
      EXPECT_NEAR(route_length(a), road.distance_m, 0.01) << what;
      EXPECT_GT(route_length(a), 1000.0) << what;
      const auto& b = coarse.driven();
      ASSERT_EQ(a.size(), b.size()) << what;
      for (std::size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].segment, b[k].segment) << what;
        EXPECT_NEAR(a[k].from_m, b[k].from_m, 1e-6) << what;
        EXPECT_NEAR(a[k].to_m, b[k].to_m, 1e-6) << what;
        EXPECT_NEAR(a[k].end_s, b[k].end_s, 1e-6) << what;
        if (k > 0 && a[k].segment == a[k - 1].segment) ++uturns;
      }
    }
  }
  EXPECT_GT(uturns, 0);  // the plus junction's dead ends
}

}  // namespace
}  // namespace urbantoll::sim
