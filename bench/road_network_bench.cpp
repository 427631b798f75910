// Cost of the road network's calls on the London St George's map (307 segments, 303 nodes):
//   (a) route_distance_m between candidate pairs, max_m = 100 m (the route table) and 1000 m (the
//       bounded Dijkstra beyond the table's 250 m), and 100 m without a table (Dijkstra), per call;
//   (b) candidates_near, radius 30 m, at most 10 candidates, per call;
//   (c) building the network (R-tree, route table), per map.
// items processed = calls ((c): networks).
#include <benchmark/benchmark.h>

#include <random>
#include <string>
#include <vector>

#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"

namespace {

using namespace urbantoll;

const map::CityMap& london() {
  static const map::CityMap m =
      map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm");
  return m;
}

Eigen::Vector3d ecef_at(const map::CityMap& m, const Eigen::Vector2d& en) {
  return gnss::enu_to_ecef(Eigen::Vector3d(en.x(), en.y(), 0.0), gnss::geodetic_to_ecef(m.origin));
}

/// Query points: random places within 10 m of a random segment.
std::vector<Eigen::Vector3d> points(const map::CityMap& m, int n) {
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> seg(0, m.segments.size() - 1);
  std::uniform_real_distribution<double> unit(0.0, 1.0), off(-10.0, 10.0);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < n; ++i) {
    const auto& s = m.segments[seg(rng)];
    const Eigen::Vector2d a = m.nodes[s.from_node].en_m, b = m.nodes[s.to_node].en_m;
    out.push_back(ecef_at(m, a + unit(rng) * (b - a) + Eigen::Vector2d(off(rng), off(rng))));
  }
  return out;
}

/// The 10 x 10 candidate pairs of each point, as a solver asks them (positions mid-segment).
std::vector<std::pair<gnss::RoadPosition, gnss::RoadPosition>> pairs(const map::RoadNetwork& net) {
  std::vector<std::pair<gnss::RoadPosition, gnss::RoadPosition>> out;
  std::vector<gnss::RoadCandidate> c(10);
  for (const auto& p : points(net.map(), 100)) {
    const int n = net.candidates_near(p, 30.0, c);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b)
        out.push_back({{c[a].key, 0.3 * c[a].length_m}, {c[b].key, 0.6 * c[b].length_m}});
  }
  return out;
}

void BM_RouteDistance(benchmark::State& state) {
  map::RoadNetworkOptions o;
  o.route_precompute_m = state.range(1) != 0 ? 250.0 : 0.0;  // 0: the Dijkstra for every call
  const map::RoadNetwork net(london(), o);
  const auto work = pairs(net);
  const auto max_m = static_cast<double>(state.range(0));
  std::size_t i = 0, reachable = 0;
  for (auto _ : state) {
    const auto& [from, to] = work[i];
    const double d = net.route_distance_m(from, to, max_m);
    benchmark::DoNotOptimize(d);
    reachable += d < gnss::kUnreachable_m;
    i = i + 1 == work.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["reachable"] = static_cast<double>(reachable) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_RouteDistance)->Args({100, 1})->Args({1000, 1})->Args({100, 0})->ArgNames({"max_m", "table"});

void BM_CandidatesNear(benchmark::State& state) {
  const map::RoadNetwork net(london());
  const auto where = points(net.map(), 1000);
  std::vector<gnss::RoadCandidate> c(10);
  std::size_t i = 0, found = 0;
  for (auto _ : state) {
    found += static_cast<std::size_t>(net.candidates_near(where[i], 30.0, c));
    benchmark::DoNotOptimize(c.data());
    i = i + 1 == where.size() ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["candidates"] = static_cast<double>(found) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_CandidatesNear);

void BM_BuildNetwork(benchmark::State& state) {
  const map::CityMap& m = london();
  std::size_t entries = 0;
  for (auto _ : state) {
    const map::RoadNetwork net(m);
    entries = net.route_table_entries();
    benchmark::DoNotOptimize(entries);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["table_entries"] = static_cast<double>(entries);
}
BENCHMARK(BM_BuildNetwork)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
