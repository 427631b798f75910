// Tests of RoadNetwork::route_path: on many random pairs of the London test map and of a jittered
// grid with one-way streets, the path's length equals route_distance_m (table and Dijkstra), its
// pieces are connected end to start, lie on their segments, drive one-way segments forward only,
// and it is absent exactly when the distance is unreachable.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/map/topology.hpp"

namespace {

using urbantoll::gnss::kUnreachable_m;
using urbantoll::gnss::RoadPosition;
using urbantoll::map::CityMap;
using urbantoll::map::PathPiece;
using urbantoll::map::RoadNetwork;
using urbantoll::map::RoadNetworkOptions;

const CityMap& london() {
  static const CityMap map = urbantoll::map::load_osm(std::string(URBANTOLL_TEST_DATA) +
                                                      "/osm-london-st-georges/st_georges_cycletrack.osm");
  return map;
}

// A 7 x 7 grid 40 m apart, jittered; one street in three one-way (either direction).
CityMap grid(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-5.0, 5.0);
  std::uniform_int_distribution<int> pick(0, 5);
  CityMap map;
  map.origin = {51.5 * M_PI / 180.0, -0.1 * M_PI / 180.0, 45.0};
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) map.nodes.push_back({0, {40.0 * i + jitter(rng), 40.0 * j + jitter(rng)}});
  const auto street = [&](std::uint32_t a, std::uint32_t b) {
    const int r = pick(rng);
    urbantoll::map::RoadSegment s;
    s.id = "g:" + std::to_string(map.segments.size());
    s.from_node = r == 1 ? b : a;
    s.to_node = r == 1 ? a : b;
    s.oneway = r <= 1;
    s.length_m = (map.nodes[s.to_node].en_m - map.nodes[s.from_node].en_m).norm();
    map.segments.push_back(s);
  };
  for (std::uint32_t i = 0; i < 7; ++i) {
    for (std::uint32_t j = 0; j < 7; ++j) {
      if (i + 1 < 7) street(7 * i + j, 7 * (i + 1) + j);
      if (j + 1 < 7) street(7 * i + j, 7 * i + j + 1);
    }
  }
  urbantoll::map::build_segments_at_node(map);
  return map;
}

double path_length(const std::vector<PathPiece>& pieces) {
  double sum = 0.0;
  for (const PathPiece& p : pieces) sum += p.length_m();
  return sum;
}

void expect_paths_match(const CityMap& map, double precompute_m, std::uint32_t seed, int pairs) {
  RoadNetworkOptions o;
  o.route_precompute_m = precompute_m;
  const RoadNetwork net(map, o);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> key(0, static_cast<std::uint32_t>(map.segments.size() - 1));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double limits[] = {30.0, 120.0, 240.0, 600.0, 5000.0};
  int found = 0, multi = 0, absent = 0;
  for (int i = 0; i < pairs; ++i) {
    RoadPosition from{key(rng), 0.0}, to{key(rng), 0.0};
    if (i % 9 == 0) to.key = from.key;
    from.along_m = unit(rng) * net.segment_length_m(from.key);
    to.along_m = unit(rng) * net.segment_length_m(to.key);
    for (const double max_m : limits) {
      const double d = net.route_distance_m(from, to, max_m);
      const auto path = net.route_path(from, to, max_m);
      ASSERT_EQ(path.has_value(), d != kUnreachable_m) << "pair " << i << " max " << max_m << " d " << d;
      if (!path) {
        ++absent;
        continue;
      }
      ++found;
      multi += path->size() > 1;
      ASSERT_FALSE(path->empty());
      EXPECT_NEAR(path_length(*path), d, 1e-6) << "pair " << i << " max " << max_m;
      EXPECT_LT(
          (net.point_en(path->front().key, path->front().from_along_m) - net.point_en(from.key, from.along_m))
              .norm(),
          1e-6);
      EXPECT_LT(
          (net.point_en(path->back().key, path->back().to_along_m) - net.point_en(to.key, to.along_m)).norm(),
          1e-6);
      for (std::size_t k = 0; k < path->size(); ++k) {
        const PathPiece& p = (*path)[k];
        const double len = net.segment_length_m(p.key);
        EXPECT_GE(p.from_along_m, 0.0);
        EXPECT_LE(p.to_along_m, len + 1e-9);
        if (map.segments[p.key].oneway) {
          EXPECT_GE(p.to_along_m, p.from_along_m) << "one-way driven backwards";
        }
        if (k + 1 < path->size()) {
          const PathPiece& q = (*path)[k + 1];
          EXPECT_LT((net.point_en(p.key, p.to_along_m) - net.point_en(q.key, q.from_along_m)).norm(), 1e-6)
              << "pieces " << k << " and " << k + 1 << " of pair " << i << " not connected";
        }
      }
    }
  }
  EXPECT_GT(found, pairs);
  EXPECT_GT(multi, pairs / 2);
  EXPECT_GT(absent, pairs / 10);
}

TEST(RoadNetworkPath, LengthEqualsRouteDistanceOnLondon) {
  expect_paths_match(london(), 250.0, 5, 300);  // table for max <= 250, Dijkstra above
}

TEST(RoadNetworkPath, LengthEqualsRouteDistanceOnOneWayGrid) {
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    expect_paths_match(grid(seed), 250.0, seed, 200);
    expect_paths_match(grid(seed), 0.0, seed + 10, 100);
  }
}

TEST(RoadNetworkPath, SamePlaceOneWayAndUnknownKeys) {
  CityMap map = grid(4);
  const RoadNetwork net(map);
  const auto same = net.route_path({3, 10.0}, {3, 10.0}, 0.0);
  ASSERT_TRUE(same.has_value());
  ASSERT_EQ(same->size(), 1u);
  EXPECT_EQ(same->front().length_m(), 0.0);
  EXPECT_FALSE(net.route_path({9999, 0.0}, {3, 1.0}, 100.0).has_value());
  EXPECT_FALSE(net.route_path({3, NAN}, {3, 1.0}, 100.0).has_value());
  // Backwards on a one-way segment: around the block, longer than the step back.
  for (std::uint32_t k = 0; k < map.segments.size(); ++k) {
    if (!map.segments[k].oneway) continue;
    const auto around = net.route_path({k, 20.0}, {k, 10.0}, 5000.0);
    if (!around) continue;
    EXPECT_GT(path_length(*around), 10.0 + 1e-9);
    EXPECT_NEAR(path_length(*around), net.route_distance_m({k, 20.0}, {k, 10.0}, 5000.0), 1e-6);
    return;
  }
  FAIL() << "no one-way segment with a way around";
}

}  // namespace
