// Throughput of single-epoch positioning on in-memory epochs (epochs/s; project target: SPP
// >= 200k epochs/s per core). The UrbanNav Hong Kong 2019 drive (GPS + BeiDou, 1760 epochs at
// 1 Hz, u-blox) is read once into memory; then
//   (a) PositioningPipeline::solve in Spp mode over every epoch (measurement building + WLS + fix),
//   (b) the same in Raim, Robust and Track modes,
//   (c) solve_wls alone on MeasurementSets built once up front (seeded with the previous
//       epoch's solution, as the engine does, and cold from the Earth's centre),
//   (d) build_measurements alone (ephemeris selection + satellite orbit/clock per satellite).
// items processed = epochs, so items_per_second is epochs/s. Counters: fix_rate (share of epochs
// with a position: a benchmark that silently stopped producing fixes would look fast),
// sats_per_epoch (usable measurements), iterations (WLS Gauss-Newton iterations per epoch).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <vector>

#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "gnss/solver/wls.hpp"

namespace {

using namespace urbantoll::gnss;

struct Dataset {
  NavStore nav;
  std::vector<ObsEpoch> epochs;
  std::vector<MeasurementSet> measurements;  // built once with default MeasurementBuilderOptions
  std::vector<double> day_of_year;
  std::size_t satellites = 0;  // usable measurements over all epochs
};

const Dataset& hk2019() {
  static const Dataset* data = [] {
    auto* d = new Dataset;
    try {
      const char* dir = URBANTOLL_TEST_DATA "/urbannav-hk-tst-2019-drive/";
      read_rinex_nav(std::string(dir) + "hksc1180.19n", d->nav);
      read_rinex_nav(std::string(dir) + "hksc1180.19b", d->nav);
      d->nav.finalize();
      RinexObsReader reader(std::string(dir) + "COM3_190428_124409.obs");
      ObsEpoch e;
      while (reader.next(e)) d->epochs.push_back(e);
      const MeasurementBuilderOptions build;
      d->measurements.resize(d->epochs.size());
      for (std::size_t i = 0; i < d->epochs.size(); ++i) {
        build_measurements(d->epochs[i], &d->nav, build, d->measurements[i]);
        d->satellites += d->measurements[i].size();
        d->day_of_year.push_back(day_of_year(d->epochs[i].time));
      }
    } catch (const std::exception& ex) {
      std::fprintf(stderr, "spp_bench: cannot load the Hong Kong 2019 drive: %s\n", ex.what());
      std::exit(1);
    }
    if (d->epochs.empty()) {
      std::fprintf(stderr, "spp_bench: no epochs read\n");
      std::exit(1);
    }
    return d;
  }();
  return *data;
}

void set_epoch_counters(benchmark::State& state, const Dataset& d, std::size_t fixes,
                        std::size_t iterations) {
  const auto passes = static_cast<double>(state.iterations());
  const auto epochs = static_cast<double>(d.epochs.size());
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) *
                          static_cast<std::int64_t>(d.epochs.size()));
  state.counters["fix_rate"] = static_cast<double>(fixes) / (passes * epochs);
  state.counters["sats_per_epoch"] = static_cast<double>(d.satellites) / epochs;
  state.counters["iterations"] = static_cast<double>(iterations) / (passes * epochs);
}

// (a), (b): the full pipeline of one receiver, epoch after epoch (it seeds each epoch with the
// previous fix, so consecutive epochs are solved in order, as in `urbantoll solve`). The names
// stay BM_Engine_* so that figures compare with earlier runs (PositionEngine is now a facade).
void engine_over_epochs(benchmark::State& state, SolveMode mode) {
  const Dataset& d = hk2019();
  PipelineOptions options;
  options.mode = mode;
  const SolveContext context{&d.nav};
  std::size_t fixes = 0, iterations = 0;
  for (auto _ : state) {
    // A fresh pipeline per pass (its state: seed, C/N0 statistics, filter); its construction
    // (estimators, integrity threshold tables) is a one-off per receiver and is not timed.
    state.PauseTiming();
    PositioningPipeline pipeline(options);
    state.ResumeTiming();
    for (const ObsEpoch& e : d.epochs) {
      const Fix fix = pipeline.solve(e, context);
      fixes += fix.has_position() ? 1 : 0;
      iterations += static_cast<std::size_t>(fix.iterations);
      benchmark::DoNotOptimize(fix.position_m.data());
    }
    benchmark::ClobberMemory();
  }
  set_epoch_counters(state, d, fixes, iterations);
}

void BM_Engine_Spp(benchmark::State& state) { engine_over_epochs(state, SolveMode::Spp); }
void BM_Engine_Raim(benchmark::State& state) { engine_over_epochs(state, SolveMode::Raim); }
void BM_Engine_Robust(benchmark::State& state) { engine_over_epochs(state, SolveMode::Robust); }
void BM_Engine_Track(benchmark::State& state) { engine_over_epochs(state, SolveMode::Track); }

// (c): the least-squares solver alone on measurements built up front.
WlsOptions wls_options(const Dataset& d) {
  WlsOptions o = PipelineOptions{}.wls;
  o.gps_klobuchar = d.nav.gps_klobuchar;  // as the pipeline does with the snapshot of each call
  o.beidou_klobuchar = d.nav.beidou_klobuchar;
  return o;
}

void solve_wls_over_epochs(benchmark::State& state, bool warm_start) {
  const Dataset& d = hk2019();
  const WlsOptions o = wls_options(d);
  std::size_t fixes = 0, iterations = 0;
  for (auto _ : state) {
    Eigen::Vector3d seed(0, 0, 0);
    for (std::size_t i = 0; i < d.measurements.size(); ++i) {
      const WlsSolution sol =
          solve_wls(d.measurements[i], o, d.epochs[i].time.tow_s(), d.day_of_year[i], seed);
      if (sol.valid) {
        ++fixes;
        if (warm_start) seed = sol.position_m;
      }
      iterations += static_cast<std::size_t>(sol.iterations);
      benchmark::DoNotOptimize(sol.position_m.data());
    }
    benchmark::ClobberMemory();
  }
  set_epoch_counters(state, d, fixes, iterations);
}

void BM_SolveWls_Warm(benchmark::State& state) { solve_wls_over_epochs(state, true); }
void BM_SolveWls_Cold(benchmark::State& state) { solve_wls_over_epochs(state, false); }

// (d): measurement building alone.
void BM_BuildMeasurements(benchmark::State& state) {
  const Dataset& d = hk2019();
  const MeasurementBuilderOptions build;
  MeasurementSet ms;
  std::size_t built = 0;
  for (auto _ : state) {
    for (const ObsEpoch& e : d.epochs) {
      build_measurements(e, &d.nav, build, ms);
      built += ms.size();
      benchmark::DoNotOptimize(ms.begin());
    }
    benchmark::ClobberMemory();
  }
  set_epoch_counters(state, d, 0, 0);
  state.counters["fix_rate"] = 0;
  state.counters["measurements"] =
      benchmark::Counter(static_cast<double>(built), benchmark::Counter::kIsRate);  // measurements/s
}

}  // namespace

BENCHMARK(BM_Engine_Spp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Engine_Raim)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Engine_Robust)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Engine_Track)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveWls_Warm)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveWls_Cold)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildMeasurements)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
