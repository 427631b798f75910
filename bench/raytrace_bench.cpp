// Ray tracer throughput in vehicle-epochs per second (one receiver, 15 satellites, trace_all) by
// bounce order: synthetic grid cities of 1024 buildings and the London / Berlin OSM extracts.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "sim/raytrace/ray_tracer.hpp"
#include "tolling/map/osm_import.hpp"

namespace {

using urbantoll::map::Building;
using urbantoll::sim::RayTracer;
using urbantoll::sim::RayTracerOptions;
using urbantoll::sim::TraceResult;

constexpr int kBlocks = 32;       // 32 x 32 = 1024 buildings
constexpr double kBlockM = 45.0;  // block pitch
constexpr int kSatellites = 15;
constexpr int kEpochs = 4096;  // distinct receiver positions / skies cycled through

struct City {
  std::vector<Building> buildings;
  std::vector<Eigen::Vector3d> receivers;           // on the streets, 1.5 m up
  std::vector<std::vector<Eigen::Vector3d>> skies;  // kSatellites unit vectors each
};

// kSatellites directions uniform on the sky cap above 5 degrees.
std::vector<Eigen::Vector3d> random_sky(std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Eigen::Vector3d> sky;
  const double s5 = std::sin(5.0 * std::numbers::pi / 180.0);
  for (int s = 0; s < kSatellites; ++s) {
    const double az = 2.0 * std::numbers::pi * unit(rng);
    const double el = std::asin(s5 + (1.0 - s5) * unit(rng));
    sky.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  }
  return sky;
}

// A seeded grid of blocks: each block one building of side_min-side_max m sides, 10-60 m high;
// each footprint is rotated by a uniform angle in [-jitter_rad, jitter_rad] (0: a Manhattan grid).
City make_city(double jitter_rad, double side_min_m = 25.0, double side_max_m = 38.0) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> side(side_min_m, side_max_m), height(10.0, 60.0), unit(0.0, 1.0);
  City city;
  for (int i = 0; i < kBlocks; ++i)
    for (int j = 0; j < kBlocks; ++j) {
      const double w = side(rng), d = side(rng);
      const Eigen::Vector2d c((i + 0.5) * kBlockM, (j + 0.5) * kBlockM);
      const double a = jitter_rad * (2.0 * unit(rng) - 1.0);
      const Eigen::Vector2d ex(std::cos(a), std::sin(a)), ey(-std::sin(a), std::cos(a));
      Building b;
      b.id = i * kBlocks + j;
      b.footprint_en_m = {c - 0.5 * w * ex - 0.5 * d * ey, c + 0.5 * w * ex - 0.5 * d * ey,
                          c + 0.5 * w * ex + 0.5 * d * ey, c - 0.5 * w * ex + 0.5 * d * ey};
      b.height_m = height(rng);
      city.buildings.push_back(b);
    }
  const RayTracer probe(city.buildings, RayTracerOptions{});
  // Receivers along street centre lines (between blocks), away from the city's edge.
  while (city.receivers.size() < static_cast<std::size_t>(kEpochs)) {
    const double along = (4.0 + 24.0 * unit(rng)) * kBlockM;
    const double across = std::floor(4.0 + 24.0 * unit(rng)) * kBlockM + 2.0 * (unit(rng) - 0.5);
    const Eigen::Vector3d rx = city.receivers.size() % 2 == 0 ? Eigen::Vector3d(along, across, 1.5)
                                                              : Eigen::Vector3d(across, along, 1.5);
    if (probe.inside_building(rx.head<2>())) continue;
    city.receivers.push_back(rx);
    city.skies.push_back(random_sky(rng));
  }
  return city;
}

// An OSM extract: receivers at random points of the drivable segments (outside footprints).
City make_osm_city(const std::string& file) {
  const urbantoll::map::CityMap map = urbantoll::map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/" + file);
  City city;
  city.buildings = map.buildings;
  const RayTracer probe(city.buildings, RayTracerOptions{});
  std::mt19937 rng(777);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, map.segments.size() - 1);
  while (city.receivers.size() < static_cast<std::size_t>(kEpochs)) {
    const auto& seg = map.segments[pick(rng)];
    const Eigen::Vector2d a = map.nodes[seg.from_node].en_m, b = map.nodes[seg.to_node].en_m;
    const Eigen::Vector2d p = a + unit(rng) * (b - a);
    if (probe.inside_building(p)) continue;
    city.receivers.emplace_back(p.x(), p.y(), 1.5);
    city.skies.push_back(random_sky(rng));
  }
  return city;
}

void run_city(benchmark::State& state, const City& city) {
  RayTracerOptions options;
  options.max_bounces = static_cast<int>(state.range(0));
  const RayTracer tracer(city.buildings, options);
  std::vector<TraceResult> out(kSatellites);
  std::size_t k = 0;
  long los = 0, paths = 0;
  for (auto _ : state) {
    tracer.trace_all(city.receivers[k], city.skies[k], out);
    for (const auto& r : out) {
      los += r.los;
      paths += r.n_paths;
    }
    benchmark::DoNotOptimize(out.data());
    k = (k + 1) % city.receivers.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  const double sats = static_cast<double>(state.iterations()) * kSatellites;
  state.counters["los_frac"] = static_cast<double>(los) / sats;
  state.counters["paths_per_sat"] = static_cast<double>(paths) / sats;
  state.counters["facades"] = static_cast<double>(tracer.facade_count());
}

void BM_RayTraceManhattan(benchmark::State& state) { run_city(state, make_city(0.0)); }

// The per-epoch part alone: candidate orientations within range, no satellite traced.
void BM_RayTraceEpochGatherOnly(benchmark::State& state) {
  const City city = make_city(0.0);
  const RayTracer tracer(city.buildings);
  std::size_t k = 0;
  for (auto _ : state) {
    tracer.trace_all(city.receivers[k], std::span<const Eigen::Vector3d>{}, std::span<TraceResult>{});
    k = (k + 1) % city.receivers.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
}
void BM_RayTraceJittered2deg(benchmark::State& state) {
  run_city(state, make_city(2.0 * std::numbers::pi / 180.0));
}
// Irregular: every footprint at its own angle within +-20 degrees (sides 20-30 m so that
// neighbours do not overlap): as many orientations as buildings, like OSM footprints.
void BM_RayTraceIrregular20deg(benchmark::State& state) {
  run_city(state, make_city(20.0 * std::numbers::pi / 180.0, 20.0, 30.0));
}
void BM_RayTraceOsmLondon(benchmark::State& state) {
  run_city(state, make_osm_city("osm-london-st-georges/st_georges_cycletrack.osm"));
}
void BM_RayTraceOsmBerlin(benchmark::State& state) {
  run_city(state, make_osm_city("osm-berlin-neukoelln/neukolln.osm"));
}

}  // namespace

BENCHMARK(BM_RayTraceManhattan)->ArgName("max_bounces")->DenseRange(0, 3);
BENCHMARK(BM_RayTraceEpochGatherOnly);
BENCHMARK(BM_RayTraceJittered2deg)->ArgName("max_bounces")->DenseRange(0, 3);
BENCHMARK(BM_RayTraceIrregular20deg)->ArgName("max_bounces")->DenseRange(1, 3);
BENCHMARK(BM_RayTraceOsmLondon)->ArgName("max_bounces")->DenseRange(1, 3);
BENCHMARK(BM_RayTraceOsmBerlin)->ArgName("max_bounces")->DenseRange(1, 3);

BENCHMARK_MAIN();
