// Cost of the Urban Trench stage per epoch of 12 satellites (project target: <= 2 us per epoch).
//   (a) predict_signal alone, per satellite (the closed form);
//   (b) TrenchStage::apply with one fixed section (azimuth/elevation at the prior, classification,
//       the mixed policy: the "trench step");
//   (c) the same with the section looked up in a SectionIndex of 2000 sections (R-tree);
//   (d) with 5 lateral hypotheses (each a trial WLS solution): what --trench-hypotheses 5 costs;
//   (e) the whole pipeline (spp) on the same measurements, without and with the trench.
// items processed = epochs (satellites for (a)).
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "gnss/urban_trench/trench_stage.hpp"
#include "tolling/trench/section_index.hpp"

namespace {

using namespace urbantoll;
using namespace urbantoll::gnss;

const Geodetic kSite{48.871 * kDegToRad, 2.3467 * kDegToRad, 80.0};  // the Grands Boulevards

StreetSection boulevard() {
  StreetSection s;
  s.width_m = 30.0;
  s.height_left_m = s.height_right_m = 21.0;
  s.lateral_p = 0.68;
  s.lateral_min_p = 0.13;
  s.lateral_max_p = 0.87;
  s.azimuth_rad = 80.0 * kDegToRad;
  s.width_sigma_m = 1.0;
  s.height_sigma_m = 2.0;
  s.lateral_sigma_p = 0.1;
  return s;
}

class FixedSection : public StreetSectionSource {
 public:
  SectionMatch section_at(const Eigen::Vector3d&) const override { return {&s_, 0.0, 0.0, 0.0}; }

 private:
  StreetSection s_ = boulevard();
};

/// Twelve GPS satellites around the sky, ranges with the trench's own extra paths.
MeasurementSet epoch_set() {
  const Eigen::Vector3d rx = geodetic_to_ecef(kSite);
  const Eigen::Matrix3d r = ecef_to_enu_rotation(kSite.lat_rad, kSite.lon_rad);
  const StreetSection s = boulevard();
  MeasurementSet ms;
  for (int i = 0; i < 12; ++i) {
    const double az = (30.0 * i + 7.0) * kDegToRad, el = (15.0 + 6.0 * i) * kDegToRad;
    const Eigen::Vector3d enu(std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el));
    Measurement m;
    m.sat = SatId{GnssSystem::Gps, static_cast<std::uint8_t>(i + 1)};
    m.sat_position_m = rx + 2.2e7 * (r.transpose() * enu);
    const SignalPrediction p = predict_signal(s, s.lateral_p, az, el);
    m.range_m = 2.2e7 + 1000.0 + p.extra_m;
    m.cn0_dbhz = 32.0 + 15.0 * std::sin(el) - 7.0 * p.reflections;
    m.carrier_freq_hz = kFreqL1_hz;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

void BM_PredictSignal(benchmark::State& state) {
  const StreetSection s = boulevard();
  double az = 0.0, el = 0.3, sum = 0.0;
  for (auto _ : state) {
    const SignalPrediction p = predict_signal(s, 0.68, az, el);
    sum += p.extra_m;
    az = az > 6.0 ? 0.0 : az + 0.37;
    el = el > 1.4 ? 0.05 : el + 0.11;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PredictSignal);

void run_stage(benchmark::State& state, const StreetSectionSource& source, int hypotheses) {
  const MeasurementSet ms = epoch_set();
  TrenchOptions o;
  o.lateral_hypotheses = hypotheses;
  TrenchStage stage(o);
  const WlsOptions wls;
  const Eigen::Vector3d prior = geodetic_to_ecef(kSite) + Eigen::Vector3d(3.0, -2.0, 4.0);
  const Eigen::Vector2d heading(std::sin(80.0 * kDegToRad), std::cos(80.0 * kDegToRad));
  MeasurementSet out;
  int nlos = 0;
  for (auto _ : state) {
    const TrenchSummary s = stage.apply(ms, prior, &heading, source, wls, 1000.0, 180.0, out);
    nlos += s.nlos;
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["nlos_per_epoch"] = static_cast<double>(nlos) / static_cast<double>(state.iterations());
}

void BM_TrenchStageFixedSection(benchmark::State& state) {
  const FixedSection source;
  run_stage(state, source, 1);
}
BENCHMARK(BM_TrenchStageFixedSection);

/// 2000 sections: 40 east-west streets of 50 sections of 20 m, 60 m apart, around the site.
trench::SectionIndex city_index() {
  trench::SectionSet set;
  set.origin = kSite;
  for (int street = 0; street < 40; ++street)
    for (int k = 0; k < 50; ++k) {
      trench::SectionRecord r;
      r.segment = std::to_string(street) + ":" + std::to_string(k);
      const double n = -1200.0 + 60.0 * street, e = -500.0 + 20.0 * k;
      r.line_en_m = {Eigen::Vector2d(e, n), Eigen::Vector2d(e + 20.0, n)};
      r.model = boulevard();
      r.model.azimuth_rad = 0.5 * kPi;
      set.sections.push_back(r);
    }
  return trench::SectionIndex(std::move(set));
}

void BM_TrenchStageSectionIndex(benchmark::State& state) {
  const trench::SectionIndex index = city_index();
  run_stage(state, index, 1);
}
BENCHMARK(BM_TrenchStageSectionIndex);

void BM_TrenchStageFiveHypotheses(benchmark::State& state) {
  const FixedSection source;
  run_stage(state, source, 5);
}
BENCHMARK(BM_TrenchStageFiveHypotheses);

void BM_PipelineSpp(benchmark::State& state) {
  const MeasurementSet ms = epoch_set();
  const FixedSection source;
  PipelineOptions o;
  o.mode = SolveMode::Spp;
  PositioningPipeline p(o);
  const bool trench = state.range(0) != 0;
  GpsTime t = GpsTime::from_week_tow(1590, 1000.0);
  for (auto _ : state) {
    const Fix f = p.solve_measurements(ms, t, 180.0, SolveContext{nullptr, trench ? &source : nullptr});
    t += 1.0;
    benchmark::DoNotOptimize(f.position_m);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PipelineSpp)->Arg(0)->Arg(1)->ArgName("trench");

}  // namespace

BENCHMARK_MAIN();
