// Cost of map-aided positioning per epoch of 12 GPS satellites on the real London network (issue
// target: >= 30k epochs/s per core with 10 candidate segments, positioning included):
//   (a) the pipeline without roads (spp, track): the reference;
//   (b) with roads, 10 candidates, unknown elimination / plane fusion, decoder / residual rule;
//   (c) track with roads (the road as a filter observation too).
// items processed = epochs; the counter "candidates" = mean candidate segments per epoch.
#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"

namespace {

using namespace urbantoll;
using namespace urbantoll::gnss;

/// The London network and a vehicle on the segment with the most neighbours within reach.
struct Site {
  map::RoadNetwork network;
  Eigen::Vector3d rx{0, 0, 0};
  explicit Site(map::CityMap m) : network(std::move(m)) {
    std::array<RoadCandidate, 16> buf{};
    int best = -1;
    for (std::uint32_t k = 0; k < network.map().segments.size(); ++k) {
      const map::RoadSegment& s = network.segment(k);
      const Eigen::Vector2d mid =
          0.5 * (network.map().nodes[s.from_node].en_m + network.map().nodes[s.to_node].en_m);
      const Eigen::Vector3d p = enu_to_ecef({mid.x(), mid.y(), 1.5}, geodetic_to_ecef(network.map().origin));
      const int n = network.candidates_near(p, 40.0, buf);
      if (n > best) {
        best = n;
        rx = p;
      }
    }
  }
};

const Site& site() {
  static const Site s(
      map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm"));
  return s;
}

/// Twelve GPS satellites around the sky; ranges to the vehicle with a deterministic metre of noise.
MeasurementSet epoch_set(const Eigen::Vector3d& rx) {
  const Geodetic g = ecef_to_geodetic(rx);
  const Eigen::Matrix3d r = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  MeasurementSet ms;
  for (int i = 0; i < 12; ++i) {
    const double az = (30.0 * i + 7.0) * kDegToRad, el = (15.0 + 6.0 * i) * kDegToRad;
    const Eigen::Vector3d enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    Measurement m;
    m.sat = SatId{GnssSystem::Gps, static_cast<std::uint8_t>(i + 1)};
    m.sat_position_m = rx + 2.2e7 * (r.transpose() * enu);
    m.range_m = 2.2e7 + 1000.0 + std::sin(1.7 * i);
    m.cn0_dbhz = 32.0 + 15.0 * std::sin(el);
    m.carrier_freq_hz = kFreqL1_hz;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

void run(benchmark::State& state, PipelineOptions o, bool roads) {
  const Site& s = site();
  o.map_aided.max_candidates = 10;
  o.map_aided.candidate_radius_m = o.map_aided.search_radius_m = 40.0;
  PositioningPipeline pipe(o);
  const MeasurementSet ms = epoch_set(s.rx);
  SolveContext ctx;
  ctx.roads = roads ? &s.network : nullptr;
  double tow = 100000.0, candidates = 0.0;
  for (auto _ : state) {
    const Fix f = pipe.solve_measurements(ms, GpsTime::from_week_tow(2050, tow), 180.0, ctx);
    candidates += f.road.candidates;
    benchmark::DoNotOptimize(f.position_m);
    tow += 1.0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["candidates"] = candidates / static_cast<double>(state.iterations());
}

PipelineOptions mode(SolveMode m) {
  PipelineOptions o;
  o.mode = m;
  return o;
}

void BM_SppNoRoads(benchmark::State& state) { run(state, mode(SolveMode::Spp), false); }
void BM_SppRoadsElimination(benchmark::State& state) { run(state, mode(SolveMode::Spp), true); }
void BM_SppRoadsFusion(benchmark::State& state) {
  PipelineOptions o = mode(SolveMode::Spp);
  o.map_aided.method = RoadMethod::PlaneFusion;
  run(state, o, true);
}
void BM_SppRoadsResidualRule(benchmark::State& state) {
  PipelineOptions o = mode(SolveMode::Spp);
  o.map_aided.selection = RoadSelectionRule::Residual;
  run(state, o, true);
}
void BM_TrackNoRoads(benchmark::State& state) { run(state, mode(SolveMode::Track), false); }
void BM_TrackRoads(benchmark::State& state) { run(state, mode(SolveMode::Track), true); }

BENCHMARK(BM_SppNoRoads);
BENCHMARK(BM_SppRoadsElimination);
BENCHMARK(BM_SppRoadsFusion);
BENCHMARK(BM_SppRoadsResidualRule);
BENCHMARK(BM_TrackNoRoads);
BENCHMARK(BM_TrackRoads);

}  // namespace

BENCHMARK_MAIN();
