// Cost of clipping road paths to the London CCZ (1164 vertices, GEOS): short path pieces as the
// charging sends them (inside, outside, crossing the boundary), and contains() on a point.
#include <benchmark/benchmark.h>

#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "tolling/map/local_frame.hpp"
#include "tolling/zones/zone_set.hpp"

namespace {

using urbantoll::zones::ZoneInterval;
using urbantoll::zones::ZoneSet;

constexpr double kDeg = std::numbers::pi / 180.0;
const urbantoll::gnss::Geodetic kLondon{51.5115 * kDeg, -0.1192 * kDeg, 0.0};

std::shared_ptr<const urbantoll::zones::PlanarZones> london() {
  static const auto pz = ZoneSet::load(std::string(URBANTOLL_TEST_DATA) + "/zones/london-ccz/london-ccz.json")
                             .in_frame(urbantoll::map::LocalFrame(kLondon));
  return pz;
}

/// 1000 random 4-point pieces of ~30 m each, around `center` within `spread_m`.
std::vector<std::vector<Eigen::Vector2d>> pieces(const Eigen::Vector2d& center, double spread_m) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-spread_m, spread_m), step(-10.0, 10.0);
  std::vector<std::vector<Eigen::Vector2d>> out(1000);
  for (auto& p : out) {
    p.push_back(center + Eigen::Vector2d(u(rng), u(rng)));
    for (int k = 0; k < 3; ++k) p.push_back(p.back() + Eigen::Vector2d(step(rng), step(rng)));
  }
  return out;
}

void run(benchmark::State& state, const std::vector<std::vector<Eigen::Vector2d>>& paths) {
  const auto pz = london();
  std::vector<ZoneInterval> out;
  std::size_t i = 0, stretches = 0;
  for (auto _ : state) {
    out.clear();
    pz->clip(paths[i++ % paths.size()], out);
    stretches += out.size();
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["stretches_per_clip"] =
      benchmark::Counter(static_cast<double>(stretches) / static_cast<double>(state.iterations()));
}

void BM_ClipInside(benchmark::State& state) { run(state, pieces({0.0, 0.0}, 300.0)); }
void BM_ClipOutside(benchmark::State& state) { run(state, pieces({6000.0, 6000.0}, 300.0)); }
// Around a boundary vertex of the zone: most pieces cross it.
void BM_ClipBoundary(benchmark::State& state) { run(state, pieces(london()->rings(0)[0][0], 15.0)); }

void BM_Contains(benchmark::State& state) {
  const auto pz = london();
  const auto paths = pieces({0.0, 0.0}, 3000.0);
  std::size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pz->contains(0, paths[i++ % paths.size()][0]));
}

}  // namespace

BENCHMARK(BM_ClipInside);
BENCHMARK(BM_ClipOutside);
BENCHMARK(BM_ClipBoundary);
BENCHMARK(BM_Contains);
BENCHMARK(BM_ClipInside)->Threads(2)->Name("BM_ClipInside_2threads");
BENCHMARK_MAIN();
