// Ray tracer throughput on a synthetic city of ~1000 buildings: vehicle-epochs per second
// (one receiver position, ~15 satellites traced with trace_all), by bounce order.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "sim/raytrace/ray_tracer.hpp"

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

// A seeded grid of blocks: each block one building of 25-38 m sides (streets 7-20 m wide),
// 10-60 m high; jitter_rad rotates each footprint by up to that angle (0: a Manhattan grid).
City make_city(double jitter_rad) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> side(25.0, 38.0), height(10.0, 60.0), unit(0.0, 1.0);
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
  // Receivers along street centre lines (between blocks), away from the city's edge.
  for (int k = 0; k < kEpochs; ++k) {
    const double along = (4.0 + 24.0 * unit(rng)) * kBlockM;
    const double across = std::floor(4.0 + 24.0 * unit(rng)) * kBlockM + 2.0 * (unit(rng) - 0.5);
    city.receivers.push_back(k % 2 == 0 ? Eigen::Vector3d(along, across, 1.5)
                                        : Eigen::Vector3d(across, along, 1.5));
    std::vector<Eigen::Vector3d> sky;
    for (int s = 0; s < kSatellites; ++s) {
      const double az = 2.0 * std::numbers::pi * unit(rng);
      const double el =
          std::asin(std::sin(5.0 * std::numbers::pi / 180.0) +
                    (1.0 - std::sin(5.0 * std::numbers::pi / 180.0)) * unit(rng));  // uniform on the sky cap
      sky.emplace_back(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    }
    city.skies.push_back(sky);
  }
  return city;
}

void run(benchmark::State& state, double jitter_rad) {
  const City city = make_city(jitter_rad);  // built outside the timed loop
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

void BM_RayTraceManhattan(benchmark::State& state) { run(state, 0.0); }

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
void BM_RayTraceJittered2deg(benchmark::State& state) { run(state, 2.0 * std::numbers::pi / 180.0); }

}  // namespace

BENCHMARK(BM_RayTraceManhattan)->ArgName("max_bounces")->DenseRange(0, 3);
BENCHMARK(BM_RayTraceEpochGatherOnly);
BENCHMARK(BM_RayTraceJittered2deg)->ArgName("max_bounces")->DenseRange(0, 3);

BENCHMARK_MAIN();
