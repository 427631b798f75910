// The Urban Trench stage in the pipeline: on ranges that carry exactly the trench's extra paths,
// the mixed solver (correct) recovers the true position, LOS-only (exclude) too when 4 LOS remain,
// and the policies' bookkeeping (order of the mixed fill, dropped satellites, annotations).
#include <gtest/gtest.h>

#include "gnss/solver/positioning_pipeline.hpp"
#include "gnss/urban_trench/nlos_correction.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using test::hong_kong;

/// One section everywhere (a test's city of a single street).
class FixedSection : public StreetSectionSource {
 public:
  explicit FixedSection(StreetSection s) : s_(s) {}
  SectionMatch section_at(const Eigen::Vector3d&) const override { return {&s_, 0.0, 0.0, 0.0}; }

 private:
  StreetSection s_;
};

StreetSection street(double azimuth_deg) {
  StreetSection s;
  s.width_m = 20.0;
  s.height_left_m = s.height_right_m = 15.0;
  s.lateral_p = 0.7;
  s.lateral_min_p = 0.15;
  s.lateral_max_p = 0.85;
  s.azimuth_rad = azimuth_deg * kDegToRad;
  return s;
}

constexpr double kClock_m = 2500.0;

/// Twelve GPS satellites; each range carries the extra path the trench predicts at the truth.
MeasurementSet trench_ranges(const StreetSection& s, int* nlos = nullptr) {
  const test::Sky sky = {
      {GnssSystem::Gps, 1, 5, 75},    {GnssSystem::Gps, 2, 40, 50},   {GnssSystem::Gps, 3, 85, 35},
      {GnssSystem::Gps, 4, 120, 60},  {GnssSystem::Gps, 5, 160, 28},  {GnssSystem::Gps, 6, 185, 45},
      {GnssSystem::Gps, 7, 215, 65},  {GnssSystem::Gps, 8, 250, 30},  {GnssSystem::Gps, 9, 280, 52},
      {GnssSystem::Gps, 10, 310, 20}, {GnssSystem::Gps, 11, 340, 40}, {GnssSystem::Gps, 12, 100, 15}};
  MeasurementSet ms;
  int n = 0;
  for (const auto& sat : sky) {
    const SignalPrediction p = predict_signal(s, s.lateral_p, sat.az_deg * kDegToRad, sat.el_deg * kDegToRad);
    if (p.signal_class == SignalClass::Blocked) continue;  // not tracked
    n += p.signal_class == SignalClass::Nlos;
    Measurement m;
    m.sat = SatId{sat.sys, static_cast<std::uint8_t>(sat.prn)};
    m.sat_position_m = test::satellite_at(hong_kong(), sat.az_deg, sat.el_deg);
    m.range_m = (m.sat_position_m - hong_kong().rx).norm() + kClock_m + p.extra_m;
    m.carrier_freq_hz = kFreqL1_hz;
    // A patch antenna's LOS law, and 7 dB lost per reflection (as the simulator draws them).
    m.cn0_dbhz = 32.0 + 15.0 * std::sin(sat.el_deg * kDegToRad) - 7.0 * p.reflections;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  if (nlos) *nlos = n;
  return ms;
}

PipelineOptions options(SolveMode mode, NlosPolicy policy) {
  PipelineOptions o;
  o.mode = mode;
  o.wls.iono = IonoModel::None;
  o.wls.troposphere = false;
  o.wls.weighting = WeightModel::Uniform;
  o.wls.model_variances = false;
  o.wls.elevation_mask_rad = 5.0 * kDegToRad;
  o.cn0_reference.adaptive = false;
  o.trench.correction.policy = policy;
  o.trench.correction.max_reflections = 3;  // these ranges follow the model exactly, to 3 reflections
  return o;
}

const GpsTime kT0 = GpsTime::from_week_tow(2050, 100000.0);

double error_m(const Fix& f) { return (f.position_m - hong_kong().rx).norm(); }

TEST(UrbanTrenchSolver, CorrectRecoversTheTruthAndNoTrenchDoesNot) {
  const StreetSection s = street(30.0);
  int nlos = 0;
  const MeasurementSet ms = trench_ranges(s, &nlos);
  ASSERT_GE(nlos, 3);
  ASSERT_GE(static_cast<int>(ms.size()) - nlos, 4);
  const FixedSection source(s);
  PositioningPipeline plain(options(SolveMode::Spp, NlosPolicy::Correct));
  const Fix f0 = plain.solve_measurements(ms, kT0, 100.0, {});
  EXPECT_GT(error_m(f0), 3.0);
  EXPECT_EQ(f0.trench.state, TrenchState::Off);
  for (NlosPolicy policy : {NlosPolicy::Correct, NlosPolicy::Exclude}) {
    PositioningPipeline p(options(SolveMode::Spp, policy));
    const Fix f = p.solve_measurements(ms, kT0, 100.0, SolveContext{nullptr, &source});
    ASSERT_TRUE(f.has_position());
    EXPECT_EQ(f.trench.state, TrenchState::Applied);
    EXPECT_EQ(f.trench.nlos, nlos);
    // The prior is the biased all-satellite fix: azimuths and elevations barely move, so the
    // classification (and the corrections) are those at the truth.
    EXPECT_LT(error_m(f), 1e-3) << to_string(policy);
    EXPECT_EQ(f.sat_results.size(), ms.size());  // dropped satellites keep their rows
    int dropped = 0;
    for (const SatResult& r : f.sat_results) {
      EXPECT_TRUE(r.trench_known);
      dropped += r.trench_dropped;
      if (r.trench_dropped) {
        EXPECT_TRUE(r.excluded);
      }
    }
    EXPECT_EQ(dropped, policy == NlosPolicy::Exclude ? nlos : 0);
  }
}

TEST(UrbanTrenchSolver, KeepClassifiesButChangesNothing) {
  const StreetSection s = street(30.0);
  const MeasurementSet ms = trench_ranges(s);
  const FixedSection source(s);
  PositioningPipeline plain(options(SolveMode::Spp, NlosPolicy::Keep)),
      keep(options(SolveMode::Spp, NlosPolicy::Keep));
  const Fix a = plain.solve_measurements(ms, kT0, 100.0, {});
  const Fix b = keep.solve_measurements(ms, kT0, 100.0, SolveContext{nullptr, &source});
  EXPECT_EQ(a.position_m, b.position_m);
  EXPECT_GT(b.trench.nlos, 0);
  EXPECT_EQ(b.trench.dropped, 0);
  EXPECT_EQ(b.trench.correction_m, 0.0);
}

TEST(UrbanTrenchSolver, EveryEstimatorTakesTheStage) {
  const StreetSection s = street(30.0);
  const MeasurementSet ms = trench_ranges(s);
  const FixedSection source(s);
  for (SolveMode mode : {SolveMode::Raim, SolveMode::Robust, SolveMode::Track}) {
    PositioningPipeline p(options(mode, NlosPolicy::Correct));
    Fix f;
    for (int k = 0; k < 3; ++k) f = p.solve_measurements(ms, kT0 + k, 100.0, SolveContext{nullptr, &source});
    ASSERT_TRUE(f.has_position()) << to_string(mode);
    EXPECT_LT(error_m(f), 0.05) << to_string(mode);
  }
}

TEST(UrbanTrenchSolver, MixedFillBringsInOneReflectionAndHighElevationFirst) {
  StreetSection s = street(0.0);
  MeasurementSet in;
  TrenchSats sats;
  // Three LOS, then NLOS with 2, 1, 1 (lower), 3 reflections.
  const int refl[] = {0, 0, 0, 2, 1, 1, 3};
  const double el[] = {70, 60, 50, 40, 30, 45, 20};
  for (int i = 0; i < 7; ++i) {
    Measurement m;
    m.sat = SatId{GnssSystem::Gps, static_cast<std::uint8_t>(i + 1)};
    m.range_m = 2e7;
    in.push_back(m);
    TrenchSat t;
    t.elevation_rad = el[i] * kDegToRad;
    t.azimuth_rad = 0.5 * kPi;
    t.prediction.signal_class = refl[i] == 0 ? SignalClass::Los : SignalClass::Nlos;
    t.prediction.reflections = refl[i];
    t.prediction.extra_m = 10.0 * refl[i];
    sats.push_back(t);
  }
  NlosCorrectionOptions o;
  o.max_reflections = 3;
  o.fill = MixedFill::UntilSolvable;
  MeasurementSet out;
  apply_nlos_policy(o, s, 0.5, SignalLevels{}, in, sats, out);
  ASSERT_EQ(out.size(), 4u);  // 3 LOS + the highest one-reflection satellite: 4 unknowns
  EXPECT_EQ(out[3].sat.prn, 6);
  EXPECT_DOUBLE_EQ(out[3].range_m, 2e7 - 10.0);
  EXPECT_GT(out[3].prior_variance_m2, o.correction_sigma_m * o.correction_sigma_m - 1e-9);
  o.fill = MixedFill::All;
  o.max_reflections = 3;
  apply_nlos_policy(o, s, 0.5, SignalLevels{}, in, sats, out);
  EXPECT_EQ(out.size(), 7u);
  EXPECT_DOUBLE_EQ(out[6].range_m, 2e7 - 30.0);
  o.max_reflections = 2;  // the 3-reflection range stays in as measured ...
  apply_nlos_policy(o, s, 0.5, SignalLevels{}, in, sats, out);
  EXPECT_EQ(out.size(), 7u);
  EXPECT_TRUE(sats[6].as_measured);
  EXPECT_DOUBLE_EQ(out[6].range_m, 2e7);
  EXPECT_EQ(out[6].sigma_override_m, 0.0);
  o.keep_uncorrectable = false;  // ... or is dropped
  apply_nlos_policy(o, s, 0.5, SignalLevels{}, in, sats, out);
  EXPECT_EQ(out.size(), 6u);
  EXPECT_TRUE(sats[6].dropped);
  o.policy = NlosPolicy::Exclude;
  apply_nlos_policy(o, s, 0.5, SignalLevels{}, in, sats, out);
  EXPECT_EQ(out.size(), 3u);
}

TEST(UrbanTrenchSolver, LateralHypothesesFindTheLane) {
  StreetSection truth = street(30.0);
  truth.lateral_p = 0.25;  // the vehicle is in the far lane; the file says 0.7
  const MeasurementSet ms = trench_ranges(truth);
  StreetSection file = truth;
  file.lateral_p = 0.7;
  const FixedSection source(file);
  PipelineOptions o = options(SolveMode::Spp, NlosPolicy::Correct);
  PositioningPipeline one(o);
  const Fix f1 = one.solve_measurements(ms, kT0, 100.0, SolveContext{nullptr, &source});
  o.trench.lateral_hypotheses = 7;  // P = 0.2, 0.3, ... 0.8 across [0.15, 0.85]
  PositioningPipeline many(o);
  const Fix f7 = many.solve_measurements(ms, kT0, 100.0, SolveContext{nullptr, &source});
  EXPECT_EQ(f7.trench.hypotheses, 7);
  EXPECT_NEAR(f7.trench.lateral_p, 0.25, 0.051);
  EXPECT_LT(error_m(f7), error_m(f1));
}

TEST(UrbanTrenchSolver, AnNlosPredictionAsStrongAsLosIsDisputedAndLeftUncorrected) {
  const StreetSection s = street(30.0);
  MeasurementSet ms = trench_ranges(s);
  const FixedSection source(s);
  PositioningPipeline p(options(SolveMode::Spp, NlosPolicy::Correct));
  Fix f = p.solve_measurements(ms, kT0, 100.0, SolveContext{nullptr, &source});  // learns the LOS level
  EXPECT_EQ(f.trench.disputed, 0);
  // The same epoch again, one NLOS signal now at the LOS level (a gap in the wall): it is kept
  // uncorrected instead of being moved by the path the wall would have made.
  std::size_t k = 0;
  for (const SatResult& r : f.sat_results)
    if (r.trench_class == SignalClass::Nlos)
      break;
    else
      ++k;
  ASSERT_LT(k, ms.size());
  const double el = f.sat_results[k].elevation_rad;
  ms[k].cn0_dbhz = 32.0 + 15.0 * std::sin(el);
  f = p.solve_measurements(ms, kT0 + 1.0, 100.0, SolveContext{nullptr, &source});
  EXPECT_EQ(f.trench.disputed, 1);
  EXPECT_EQ(f.sat_results[k].correction_m, 0.0);
}

TEST(UrbanTrenchSolver, OptionsAreValidated) {
  PipelineOptions o;
  o.trench.lateral_hypotheses = 0;
  EXPECT_NE(o.validate().find("lateral_hypotheses"), std::string::npos);
  o = PipelineOptions{};
  o.trench.correction.correction_sigma_m = -1;
  EXPECT_NE(o.validate().find("correction_sigma_m"), std::string::npos);
  EXPECT_THROW(nlos_policy_from_string("drop"), std::invalid_argument);
}

}  // namespace
}  // namespace urbantoll::gnss
