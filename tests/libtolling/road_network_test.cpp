// Tests of the road network: candidates near a position against a brute-force scan of the London
// map, the candidates' fields and road heights, projections, route distances against a plain
// Dijkstra over a graph split at the two positions (synthetic grid with one-way streets, London),
// sections per segment, concurrent const calls and the options.
#include "tolling/map/road_network.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <numbers>
#include <queue>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/topology.hpp"

namespace {

using urbantoll::gnss::Geodetic;
using urbantoll::gnss::kUnreachable_m;
using urbantoll::gnss::RoadCandidate;
using urbantoll::gnss::RoadPosition;
using urbantoll::map::CityMap;
using urbantoll::map::LocalFrame;
using urbantoll::map::RoadNetwork;
using urbantoll::map::RoadNetworkOptions;
using urbantoll::map::RoadSegment;
using V2 = Eigen::Vector2d;

constexpr double kDeg = std::numbers::pi / 180.0;
const Geodetic kOrigin{51.5 * kDeg, -0.1 * kDeg, 45.0};
const std::string kLondon =
    std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm";

const CityMap& london() {
  static const CityMap map = urbantoll::map::load_osm(kLondon);
  return map;
}

// A point `up_m` above the map's local plane (as the map's own east/north are measured).
Eigen::Vector3d ecef_at(const CityMap& map, const V2& en, double up_m) {
  return urbantoll::gnss::enu_to_ecef(Eigen::Vector3d(en.x(), en.y(), up_m),
                                      urbantoll::gnss::geodetic_to_ecef(map.origin));
}

// A point at an ellipsoidal height above the plane point `en`.
Eigen::Vector3d ecef_at_height(const CityMap& map, const V2& en, double height_m) {
  Geodetic g = LocalFrame(map.origin).to_geodetic(en);
  g.height_m = height_m;
  return urbantoll::gnss::geodetic_to_ecef(g);
}

// Distance from a point to a segment, written independently of the network's projection.
double brute_distance(const V2& p, const V2& a, const V2& b) {
  const V2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::max(0.0, std::min(1.0, (p - a).dot(ab) / l2)) : 0.0;
  return (a + t * ab - p).norm();
}

std::vector<std::pair<double, std::uint32_t>> brute_candidates(const CityMap& map, const V2& p,
                                                               double radius_m) {
  std::vector<std::pair<double, std::uint32_t>> all;
  for (std::uint32_t k = 0; k < map.segments.size(); ++k) {
    const auto& s = map.segments[k];
    const double d = brute_distance(p, map.nodes[s.from_node].en_m, map.nodes[s.to_node].en_m);
    if (d <= radius_m) all.emplace_back(d, k);
  }
  std::sort(all.begin(), all.end());
  return all;
}

TEST(RoadNetwork, CandidatesMatchBruteForceOnLondon) {
  const CityMap& map = london();
  const RoadNetwork net(map);
  V2 lo = map.nodes[0].en_m, hi = lo;
  for (const auto& n : map.nodes) {
    lo = lo.cwiseMin(n.en_m);
    hi = hi.cwiseMax(n.en_m);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(lo.x() - 50.0, hi.x() + 50.0), uy(lo.y() - 50.0, hi.y() + 50.0);
  std::uniform_real_distribution<double> ur(0.5, 80.0);
  std::vector<RoadCandidate> small(8), large(400);
  int non_empty = 0, truncated = 0;
  for (int i = 0; i < 1000; ++i) {
    const V2 p(ux(rng), uy(rng));
    const double radius = ur(rng);
    const auto expected = brute_candidates(map, p, radius);
    const Eigen::Vector3d ecef = ecef_at(map, p, 0.0);
    const int n_large = net.candidates_near(ecef, radius, large);
    ASSERT_EQ(n_large, static_cast<int>(expected.size())) << "point " << i;
    for (int k = 0; k < n_large; ++k) {
      EXPECT_EQ(large[k].key, expected[k].second) << "point " << i << " rank " << k;
      EXPECT_NEAR(large[k].distance_m, expected[k].first, 1e-6);
    }
    const int n_small = net.candidates_near(ecef, radius, small);
    ASSERT_EQ(n_small, std::min<int>(8, n_large));
    for (int k = 0; k < n_small; ++k) EXPECT_EQ(small[k].key, large[k].key);
    // The height is ignored up to the frame's tilt away from its origin (17 m x 1 km / R ~ 3 mm).
    std::vector<RoadCandidate> above(1);
    if (net.candidates_near(ecef_at_height(map, p, map.origin.height_m + 17.0), radius + 0.01, above) > 0) {
      EXPECT_NEAR(above[0].distance_m, large[0].distance_m, 1e-2);
    }
    non_empty += n_large > 0;
    truncated += n_large > 8;
  }
  EXPECT_GT(non_empty, 300);  // the scan exercised real answers ...
  EXPECT_GT(truncated, 50);   // ... and full buffers
}

TEST(RoadNetwork, CandidateFieldsAndRoadHeights) {
  const CityMap& map = london();
  RoadNetworkOptions o;
  o.road_height_m = 52.0;
  o.height_sigma_m = 1.5;
  RoadNetwork net(map, o);
  const std::uint32_t key = 10;
  net.set_segment_height(key, 61.0);
  EXPECT_DOUBLE_EQ(net.segment_height_m(key), 61.0);
  EXPECT_DOUBLE_EQ(net.segment_height_m(key + 1), 52.0);
  const RoadSegment& s = map.segments[key];
  const V2 a = map.nodes[s.from_node].en_m, b = map.nodes[s.to_node].en_m;
  std::vector<RoadCandidate> out(50);
  const int n = net.candidates_near(ecef_at(map, 0.5 * (a + b), 0.0), 0.01, out);
  ASSERT_GE(n, 1);
  const auto it =
      std::find_if(out.begin(), out.begin() + n, [&](const RoadCandidate& c) { return c.key == key; });
  ASSERT_NE(it, out.begin() + n);
  EXPECT_NEAR(it->distance_m, 0.0, 1e-6);
  EXPECT_NEAR(it->length_m, s.length_m, 1e-9);
  EXPECT_DOUBLE_EQ(it->half_width_m, 0.5 * s.width_m);
  EXPECT_DOUBLE_EQ(it->height_sigma_m, 1.5);
  EXPECT_EQ(it->oneway, s.oneway);
  const Geodetic start = urbantoll::gnss::ecef_to_geodetic(it->start_m);
  const Geodetic end = urbantoll::gnss::ecef_to_geodetic(it->end_m);
  EXPECT_NEAR(start.height_m, 61.0, 1e-6);
  EXPECT_NEAR(end.height_m, 61.0, 1e-6);
  const LocalFrame frame(map.origin);
  EXPECT_LT((frame.to_en(start.lat_rad, start.lon_rad) - a).norm(), 1e-6);
  EXPECT_LT((frame.to_en(end.lat_rad, end.lon_rad) - b).norm(), 1e-6);
  // The default height is the origin's.
  const RoadNetwork by_origin(map);
  EXPECT_DOUBLE_EQ(by_origin.segment_height_m(key), map.origin.height_m);
  std::vector<double> table(map.segments.size(), std::numeric_limits<double>::quiet_NaN());
  table[3] = 7.0;
  net.set_segment_heights(table);
  EXPECT_DOUBLE_EQ(net.segment_height_m(3), 7.0);
  EXPECT_DOUBLE_EQ(net.segment_height_m(key), 61.0);  // NaN keeps
  EXPECT_THROW(net.set_segment_height(static_cast<std::uint32_t>(map.segments.size()), 1.0),
               std::out_of_range);
  EXPECT_THROW(net.set_segment_height(0, std::nan("")), std::invalid_argument);
  table.push_back(1.0);
  EXPECT_THROW(net.set_segment_heights(table), std::invalid_argument);
}

// A single straight street and helpers to build synthetic maps.
CityMap synthetic(const std::vector<V2>& nodes, const std::vector<std::tuple<int, int, bool>>& segments) {
  CityMap map;
  map.origin = kOrigin;
  for (const auto& n : nodes) map.nodes.push_back({0, n});
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const auto [a, b, oneway] = segments[k];
    RoadSegment s;
    s.id = "s:" + std::to_string(k);
    s.from_node = static_cast<std::uint32_t>(a);
    s.to_node = static_cast<std::uint32_t>(b);
    s.length_m = (nodes[b] - nodes[a]).norm();
    s.width_m = 6.0;
    s.lanes = 2;
    s.oneway = oneway;
    map.segments.push_back(s);
  }
  urbantoll::map::build_segments_at_node(map);
  return map;
}

TEST(RoadNetwork, ProjectionSignsAndClamps) {
  const RoadNetwork net(synthetic({{0, 0}, {100, 0}}, {{0, 1, false}}));
  const auto p = net.project(0, ecef_at(net.map(), {30, -5}, 10.0));
  EXPECT_NEAR(p.along_m, 30.0, 1e-6);
  EXPECT_NEAR(p.lateral_m, 5.0, 1e-6);  // south of an eastbound street: its right
  EXPECT_NEAR(p.distance_m, 5.0, 1e-6);
  const auto q = net.project(0, ecef_at(net.map(), {-10, 2}, 10.0));
  EXPECT_NEAR(q.along_m, 0.0, 1e-9);
  EXPECT_NEAR(q.lateral_m, -2.0, 1e-6);
  EXPECT_NEAR(q.distance_m, std::hypot(10.0, 2.0), 1e-6);
  EXPECT_THROW(net.project(1, Eigen::Vector3d::Zero()), std::out_of_range);
  EXPECT_EQ(net.key_of("s:0"), 0u);
  EXPECT_FALSE(net.key_of("nope").has_value());
  EXPECT_EQ(net.segment(0).id, "s:0");
  EXPECT_THROW(net.segment(1), std::out_of_range);
}

// Reference route length: a plain, unbounded Dijkstra over the node graph with both positions
// inserted as nodes of their (split) segments.
double brute_route(const CityMap& map, const RoadPosition& from, const RoadPosition& to) {
  const std::size_t n = map.nodes.size();
  const std::size_t P = n, Q = n + 1;
  std::vector<std::vector<std::pair<std::size_t, double>>> adj(n + 2);
  const auto add = [&](std::size_t a, std::size_t b, double len, bool oneway) {
    adj[a].emplace_back(b, len);
    if (!oneway) adj[b].emplace_back(a, len);
  };
  for (std::uint32_t k = 0; k < map.segments.size(); ++k) {
    const auto& s = map.segments[k];
    const double len = (map.nodes[s.to_node].en_m - map.nodes[s.from_node].en_m).norm();
    // The positions on this segment, by distance along it, between its two nodes.
    std::vector<std::pair<double, std::size_t>> cuts;
    if (k == from.key) cuts.emplace_back(std::clamp(from.along_m, 0.0, len), P);
    if (k == to.key) cuts.emplace_back(std::clamp(to.along_m, 0.0, len), Q);
    std::sort(cuts.begin(), cuts.end());
    cuts.insert(cuts.begin(), {0.0, s.from_node});
    cuts.emplace_back(len, s.to_node);
    for (std::size_t i = 0; i + 1 < cuts.size(); ++i)
      add(cuts[i].second, cuts[i + 1].second, cuts[i + 1].first - cuts[i].first, s.oneway);
  }
  std::vector<double> dist(n + 2, std::numeric_limits<double>::infinity());
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  dist[P] = 0.0;
  heap.emplace(0.0, P);
  while (!heap.empty()) {
    const auto [d, u] = heap.top();
    heap.pop();
    if (d > dist[u]) continue;
    for (const auto& [v, len] : adj[u]) {
      if (d + len < dist[v]) {
        dist[v] = d + len;
        heap.emplace(dist[v], v);
      }
    }
  }
  return dist[Q];
}

// A 6 x 6 grid of streets about 20-40 m apart, jittered, with one street in three one-way (either
// direction) and a few missing.
CityMap grid_city(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-6.0, 6.0);
  std::uniform_int_distribution<int> pick(0, 8);
  std::vector<V2> nodes;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) nodes.emplace_back(30.0 * i + jitter(rng), 30.0 * j + jitter(rng));
  std::vector<std::tuple<int, int, bool>> segs;
  const auto street = [&](int a, int b) {
    const int r = pick(rng);
    if (r == 0) return;  // missing
    if (r <= 2)
      segs.emplace_back(a, b, true);
    else if (r <= 4)
      segs.emplace_back(b, a, true);
    else
      segs.emplace_back(a, b, false);
  };
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      if (i + 1 < 6) street(6 * i + j, 6 * (i + 1) + j);
      if (j + 1 < 6) street(6 * i + j, 6 * i + j + 1);
    }
  }
  return synthetic(nodes, segs);
}

void expect_routes_match(const CityMap& map, double precompute_m, std::uint32_t seed, int pairs) {
  RoadNetworkOptions o;
  o.route_precompute_m = precompute_m;
  const RoadNetwork net(map, o);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<std::uint32_t> key(0, static_cast<std::uint32_t>(map.segments.size() - 1));
  std::uniform_real_distribution<double> unit(-0.05, 1.05);  // a few beyond the ends: clamped
  const double limits[] = {0.0, 15.0, 40.0, 100.0, 160.0, 400.0, kUnreachable_m};
  int reachable = 0, cut_by_limit = 0;
  for (int i = 0; i < pairs; ++i) {
    RoadPosition from{key(rng), 0.0}, to{key(rng), 0.0};
    if (i % 7 == 0) to.key = from.key;  // same segment often
    from.along_m = unit(rng) * map.segments[from.key].length_m;
    to.along_m = unit(rng) * map.segments[to.key].length_m;
    const double expected = brute_route(map, from, to);
    for (const double max_m : limits) {
      const double got = net.route_distance_m(from, to, max_m);
      if (std::isfinite(expected) && expected <= max_m) {
        ASSERT_NEAR(got, expected, 1e-6) << "pair " << i << " " << from.key << "@" << from.along_m << " -> "
                                         << to.key << "@" << to.along_m << " max " << max_m;
        ++reachable;
      } else {
        ASSERT_EQ(got, kUnreachable_m) << "pair " << i << " expected " << expected << " max " << max_m;
        cut_by_limit += std::isfinite(expected);
      }
    }
  }
  EXPECT_GT(reachable, pairs);
  EXPECT_GT(cut_by_limit, pairs / 4);
}

TEST(RoadNetwork, RoutesMatchBruteForceOnOneWayGrid) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const CityMap map = grid_city(seed);
    expect_routes_match(map, 250.0, seed, 400);  // table for max <= 250, Dijkstra above
    expect_routes_match(map, 0.0, seed, 200);    // Dijkstra only
    expect_routes_match(map, 50.0, seed, 200);   // both, small table
  }
}

TEST(RoadNetwork, RoutesMatchBruteForceOnLondon) { expect_routes_match(london(), 250.0, 11, 400); }

TEST(RoadNetwork, RouteRulesOnOneStreet) {
  // 0 -> 1 two-way (100 m), 1 -> 2 one-way (50 m), 2 -> 0 one-way back (a triangle's third side).
  const CityMap map = synthetic({{0, 0}, {100, 0}, {100, 50}}, {{0, 1, false}, {1, 2, true}, {2, 0, true}});
  const RoadNetwork net(map);
  EXPECT_DOUBLE_EQ(net.route_distance_m({0, 10}, {0, 70}, 100), 60.0);  // forward
  EXPECT_DOUBLE_EQ(net.route_distance_m({0, 70}, {0, 10}, 100), 60.0);  // backward, two-way
  EXPECT_EQ(net.route_distance_m({0, 70}, {0, 10}, 59.9), kUnreachable_m);
  EXPECT_DOUBLE_EQ(net.route_distance_m({1, 10}, {1, 40}, 100), 30.0);  // forward on a one-way
  const double around = 10.0 + std::hypot(100.0, 50.0) + 100.0 + 10.0;  // 1@40 -> 2 -> 0 -> 1 -> 1@10
  EXPECT_NEAR(net.route_distance_m({1, 40}, {1, 10}, 1000), around, 1e-9);
  EXPECT_EQ(net.route_distance_m({1, 40}, {1, 10}, 200), kUnreachable_m);
  EXPECT_NEAR(net.route_distance_m({0, 90}, {1, 5}, 100), 15.0, 1e-9);
  EXPECT_NEAR(net.route_distance_m({1, 5}, {0, 90}, 1000), 45.0 + std::hypot(100.0, 50.0) + 90.0, 1e-9);
  EXPECT_EQ(net.route_distance_m({7, 0}, {0, 0}, 100), kUnreachable_m);  // unknown key
  EXPECT_EQ(net.route_distance_m({0, std::nan("")}, {0, 0}, 100), kUnreachable_m);
  EXPECT_GT(net.route_table_entries(), 3u);
}

urbantoll::trench::SectionRecord section(const std::string& segment, std::vector<V2> line,
                                         std::uint32_t tag) {
  urbantoll::trench::SectionRecord r;
  r.segment = segment;
  r.line_en_m = std::move(line);
  r.model.width_m = 20.0 + tag;  // tells the sections apart after SectionIndex renumbers them
  return r;
}

TEST(RoadNetwork, SectionOnPicksTheExtentOrTheNearest) {
  const CityMap map = synthetic({{0, 0}, {100, 0}, {100, 80}}, {{0, 1, false}, {1, 2, false}});
  EXPECT_EQ(RoadNetwork(map).section_on(0, 10.0), nullptr);  // no index
  // The section set in another frame, 500 m east and 300 m north of the map's origin.
  const LocalFrame map_frame(map.origin);
  urbantoll::trench::SectionSet set;
  set.origin = map_frame.to_geodetic({500.0, 300.0});
  const LocalFrame set_frame(set.origin);
  const auto in_set = [&](const V2& en) {
    const Geodetic g = map_frame.to_geodetic(en);
    return set_frame.to_en(g.lat_rad, g.lon_rad);
  };
  set.sections.push_back(section("s:0", {in_set({0, 0}), in_set({40, 0})}, 0));
  set.sections.push_back(section("s:0", {in_set({100, 0}), in_set({40, 0})}, 1));  // drawn backwards
  set.sections.push_back(section("s:1", {in_set({100, 10}), in_set({100, 30})}, 2));
  set.sections.push_back(section("s:1", {in_set({100, 20}), in_set({100, 50})}, 3));  // overlaps 2
  auto index = std::make_shared<const urbantoll::trench::SectionIndex>(set);
  const RoadNetwork net(map, {}, index);
  const auto width = [&](std::uint32_t key, double along) {
    const auto* s = net.section_on(key, along);
    return s == nullptr ? -1.0 : s->width_m;
  };
  EXPECT_DOUBLE_EQ(width(0, 10.0), 20.0);
  EXPECT_DOUBLE_EQ(width(0, 39.0), 20.0);
  EXPECT_DOUBLE_EQ(width(0, 41.0), 21.0);
  EXPECT_DOUBLE_EQ(width(0, 99.0), 21.0);
  EXPECT_DOUBLE_EQ(width(0, 130.0), 21.0);  // past the end: the nearest
  EXPECT_DOUBLE_EQ(width(0, -5.0), 20.0);
  EXPECT_DOUBLE_EQ(width(1, 0.0), 22.0);
  EXPECT_DOUBLE_EQ(width(1, 25.0), 22.0);  // in both: the lower index
  EXPECT_DOUBLE_EQ(width(1, 40.0), 23.0);
  EXPECT_DOUBLE_EQ(width(1, 70.0), 23.0);
  EXPECT_EQ(net.section_on(2, 0.0), nullptr);  // unknown key
}

TEST(RoadNetwork, ConcurrentConstCalls) {
  const CityMap& map = london();
  RoadNetworkOptions o;
  o.route_precompute_m = 60.0;  // some calls take the Dijkstra with its per-thread scratch
  const RoadNetwork net(map, o);
  std::vector<Eigen::Vector3d> points;
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::uint32_t> key(0, static_cast<std::uint32_t>(map.segments.size() - 1));
  for (int i = 0; i < 200; ++i)
    points.push_back(ecef_at(map, map.nodes[key(rng) % map.nodes.size()].en_m, 0.0));
  const auto run = [&](std::vector<double>& out) {
    std::vector<RoadCandidate> c(10);
    for (const auto& p : points) {
      const int n = net.candidates_near(p, 40.0, c);
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b)
          out.push_back(net.route_distance_m({c[a].key, 1.0}, {c[b].key, 2.0}, a % 2 == 0 ? 50.0 : 150.0));
    }
  };
  std::vector<double> reference;
  run(reference);
  std::vector<std::vector<double>> results(4);
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back([&run, &r] { run(r); });
  for (auto& t : threads) t.join();
  for (const auto& r : results) EXPECT_EQ(r, reference);
  EXPECT_GT(reference.size(), 1000u);
}

TEST(RoadNetwork, RefusesBadOptionsAndMaps) {
  RoadNetworkOptions o;
  EXPECT_EQ(o.validate(), "");
  o.height_sigma_m = 0.0;
  EXPECT_NE(o.validate(), "");
  o = {};
  o.road_height_m = std::numeric_limits<double>::infinity();
  EXPECT_NE(o.validate(), "");
  o = {};
  o.lane_width_m = -1.0;
  EXPECT_NE(o.validate(), "");
  o = {};
  o.route_precompute_m = std::nan("");
  EXPECT_NE(o.validate(), "");
  EXPECT_THROW(RoadNetwork(synthetic({{0, 0}, {1, 0}}, {{0, 1, false}}), o), std::invalid_argument);
  CityMap bad = synthetic({{0, 0}, {1, 0}}, {{0, 1, false}});
  bad.segments[0].to_node = 5;
  EXPECT_THROW(RoadNetwork{bad}, std::invalid_argument);
  const RoadNetwork net(synthetic({{0, 0}, {100, 0}}, {{0, 1, false}}));
  std::vector<RoadCandidate> out(4);
  const Eigen::Vector3d p = ecef_at(net.map(), {50, 1}, 0.0);
  EXPECT_EQ(net.candidates_near(p, -1.0, out), 0);
  EXPECT_EQ(net.candidates_near(p, std::nan(""), out), 0);
  EXPECT_EQ(net.candidates_near(Eigen::Vector3d::Constant(std::nan("")), 10.0, out), 0);
  EXPECT_EQ(net.candidates_near(p, 10.0, std::span<RoadCandidate>()), 0);
  EXPECT_EQ(net.candidates_near(p, 10.0, out), 1);
  EXPECT_EQ(net.candidates_near(p, 0.5, out), 0);
}

}  // namespace
