// Throughput of the urban scene simulator (vehicle-epochs/s per core; project target >= 10k on a
// city of ~1000 buildings). Scene: grid:8,8,80,15,65,35 (1052 buildings, 8 x 8 blocks, heights
// 30-100 m), satellites from brdc1820.10n (GPS), 1 Hz. Benchmarks:
//   (a) Simulator::next, full model (satellite states per epoch, tracing, signals), 50 vehicles,
//   (b) the same with an empty building set (everything but the ray tracer),
//   (c) SatStateCache::update alone (once per epoch time, shared by all vehicles).
// items processed = vehicle-epochs (or epoch times for (c)). Counters: obs_per_vehicle_epoch and
// nlos_share (a benchmark that silently stopped tracing would look fast).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "sim/scene/scene.hpp"
#include "sim/signal/sat_state_cache.hpp"
#include "sim/simulator/simulator.hpp"

namespace {

using namespace urbantoll;

const gnss::NavStore& nav() {
  static const gnss::NavStore* store = [] {
    auto* s = new gnss::NavStore;  // leaked on purpose: lives for the whole benchmark process
    gnss::read_rinex_nav(std::string(URBANTOLL_TEST_DATA) + "/rtklib-static-2005/brdc1820.10n", *s);
    s->finalize();
    return s;
  }();
  return *store;
}

const map::CityMap& city() {
  static const map::CityMap m = sim::make_scene("grid:8,8,80,15,65,35", nullptr, 1);
  return m;
}

sim::SimulatorOptions options(int vehicles, double duration_s) {
  sim::SimulatorOptions o;
  o.start = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 1, 10, 0.0});
  o.duration_s = duration_s;
  o.rate_hz = 1.0;
  o.vehicles = vehicles;
  o.seed = 1;
  return o;
}

void run(benchmark::State& state, const std::vector<map::Building>& buildings) {
  const sim::RayTracer tracer(buildings);
  const int vehicles = static_cast<int>(state.range(0));
  std::size_t vehicle_epochs = 0, obs = 0, nlos = 0;
  std::vector<sim::VehicleEpoch> out;
  auto sim = std::make_unique<sim::Simulator>(city(), tracer, nav(), options(vehicles, 3600.0));
  for (auto _ : state) {
    if (!sim->next(out)) {
      state.PauseTiming();
      sim = std::make_unique<sim::Simulator>(city(), tracer, nav(), options(vehicles, 3600.0));
      state.ResumeTiming();
      continue;
    }
    vehicle_epochs += out.size();
    for (const auto& e : out) {
      obs += e.labels.size();
      for (const auto& l : e.labels) nlos += l.cls == sim::SignalClass::Nlos;
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(vehicle_epochs));
  state.counters["obs_per_vehicle_epoch"] =
      static_cast<double>(obs) / static_cast<double>(std::max<std::size_t>(1, vehicle_epochs));
  state.counters["nlos_share"] =
      static_cast<double>(nlos) / static_cast<double>(std::max<std::size_t>(1, obs));
  state.counters["buildings"] = static_cast<double>(buildings.size());
}

void BM_SimulatorCity(benchmark::State& state) { run(state, city().buildings); }
void BM_SimulatorOpenSky(benchmark::State& state) { run(state, {}); }

void BM_SatStateCacheUpdate(benchmark::State& state) {
  sim::SatStateCache cache(nav(), 0x1F, city().origin);
  gnss::GpsTime t = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 1, 10, 0.0});
  std::size_t sats = 0;
  for (auto _ : state) {
    cache.update(t);
    sats += cache.sats().size();
    t += 1.0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["sats"] = static_cast<double>(sats) / static_cast<double>(state.iterations());
}

}  // namespace

BENCHMARK(BM_SimulatorCity)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimulatorOpenSky)->Arg(50)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SatStateCacheUpdate)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
