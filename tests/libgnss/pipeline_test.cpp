// The positioning pipeline and its units on synthetic skies (tests/support) and the Hong Kong
// drive: the shared measurement model, WLS + FDE, the consensus and tracking estimators behind
// one interface, the reasons of fixes without a position, option validation, C/N0 reference
// adaptation, epoch ordering, the PositionEngine facade, and the ephemeris snapshot per call.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "gnss/solver/measurement_model.hpp"
#include "gnss/solver/position_engine.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using test::hong_kong;
using test::satellite_at;
using test::SatSpec;

// Ten GPS and three BeiDou satellites over Hong Kong (tests/support).
const test::Sky kSky = test::hong_kong_sky();
constexpr double kSigma_m = 1.5;
constexpr double kGpsClock_m = 3000.0, kBdsClock_m = -700.0;

/// Exact pseudoranges (plus `bias_m[i]`) from the Hong Kong site, already corrected.
MeasurementSet make_set(const test::Sky& sky, const std::vector<double>& bias_m = {}) {
  MeasurementSet ms;
  for (std::size_t i = 0; i < sky.size(); ++i) {
    const SatSpec& s = sky[i];
    Measurement m;
    m.sat = SatId{s.sys, static_cast<std::uint8_t>(s.prn)};
    m.sat_position_m = satellite_at(hong_kong(), s.az_deg, s.el_deg);
    m.range_m = (m.sat_position_m - hong_kong().rx).norm() +
                (s.sys == GnssSystem::Beidou ? kBdsClock_m : kGpsClock_m) +
                (i < bias_m.size() ? bias_m[i] : 0.0);
    m.carrier_freq_hz = kFreqL1_hz;
    m.cn0_dbhz = 45.0;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

std::vector<double> bias_on(std::vector<std::size_t> sats, double b_m) {
  std::vector<double> v(kSky.size(), 0.0);
  for (std::size_t k : sats) v[k] = b_m;
  return v;
}

PipelineOptions synthetic_options(SolveMode mode) {
  PipelineOptions o;
  o.mode = mode;
  o.wls.iono = IonoModel::None;
  o.wls.troposphere = false;
  o.wls.weighting = WeightModel::Uniform;
  o.wls.sigma0_m = kSigma_m;
  o.wls.model_variances = false;
  o.cn0_reference.adaptive = false;
  return o;
}

const GpsTime kT0 = GpsTime::from_week_tow(2051, 345600.0);

double horizontal_error_m(const Fix& f) {
  const Eigen::Vector3d d = ecef_to_enu(f.position_m, hong_kong().rx);
  return std::hypot(d.x(), d.y());
}

std::shared_ptr<const IntegrityThresholds> thresholds() {
  return std::make_shared<const IntegrityThresholds>(1e-3, 1e-3);
}

// ------------------------------------------------------------------------------ measurement model

TEST(MeasurementModel, AzimuthElevationAgreesWithTheFramesModule) {
  const test::Frame& f = hong_kong();
  const Geodetic g = ecef_to_geodetic(f.rx);
  const Eigen::Matrix3d r = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  for (const SatSpec& s : kSky) {
    const Eigen::Vector3d sat = satellite_at(f, s.az_deg, s.el_deg);
    const AzEl a = azimuth_elevation(r, (sat - f.rx).normalized());
    const AzEl b = azimuth_elevation(f.rx, g, sat);
    EXPECT_NEAR(a.azimuth_rad, s.az_deg * kDegToRad, 1e-9);
    EXPECT_NEAR(a.elevation_rad, s.el_deg * kDegToRad, 1e-9);
    EXPECT_NEAR(a.azimuth_rad, b.azimuth_rad, 1e-12);
    EXPECT_NEAR(a.elevation_rad, b.elevation_rad, 1e-12);
  }
}

TEST(MeasurementModel, BeidouTimeWrapsIntoTheWeek) {
  EXPECT_DOUBLE_EQ(bdt_tow_s(100.0), 86.0);
  EXPECT_DOUBLE_EQ(bdt_tow_s(5.0), 604800.0 - 9.0);
}

TEST(MeasurementModel, ReceptionFrameRotationIsSkippedWhenAlreadyApplied) {
  Measurement m;
  m.sat_position_m = satellite_at(hong_kong(), 90.0, 45.0);
  m.sat_in_reception_frame = true;
  EXPECT_EQ(satellite_position_at_reception(m, hong_kong().rx), m.sat_position_m);
  m.sat_in_reception_frame = false;
  const Eigen::Vector3d rotated = satellite_position_at_reception(m, hong_kong().rx);
  // omega_e * tau * |r_sat|: ~ 7.3e-5 * 0.07 s * 26 560 km ~ 140 m, about z only.
  EXPECT_GT((rotated - m.sat_position_m).norm(), 50.0);
  EXPECT_DOUBLE_EQ(rotated.z(), m.sat_position_m.z());
}

// -------------------------------------------------------------------------------------- estimators

EpochInput input(const MeasurementSet& ms, const WlsOptions& wls, GpsTime t = kT0,
                 MeasurementResults* models = nullptr) {
  return EpochInput{ms, t, 120.0, wls, Eigen::Vector3d::Zero(), models};
}

Fix run(Estimator& estimator, const EpochInput& in) {
  Fix fix;
  estimator.estimate(in, fix);
  return fix;
}

TEST(WlsFdeEstimator, ExcludesOneFaultAndReportsIt) {
  const PipelineOptions o = synthetic_options(SolveMode::Raim);
  WlsFdeEstimator raim(o.fde, thresholds());
  const MeasurementSet ms = make_set(kSky, bias_on({4}, 60.0));
  MeasurementResults models;
  Fix fix;
  const Estimate e = raim.estimate(input(ms, o.wls, kT0, &models), fix);
  EXPECT_EQ(fix.status, FixStatus::Excluded);
  EXPECT_EQ(fix.reason, FixReason::Ok);
  ASSERT_EQ(fix.excluded_sats.size(), 1u);
  EXPECT_EQ(fix.excluded_sats[0], ms[4].sat);
  EXPECT_LT(horizontal_error_m(fix), 1e-3);
  EXPECT_GT(fix.hpl_m, 0.0);
  EXPECT_TRUE(e.seeds_next_epoch);
  EXPECT_EQ(e.single_epoch.position_m, fix.position_m);
  // The reference models are the all-satellite solution's: the faulty satellite was used there.
  ASSERT_EQ(models.size(), ms.size());
  EXPECT_TRUE(models[4].used);
}

TEST(WlsFdeEstimator, WithoutExclusionTheFixIsUncheckedOrFailed) {
  PipelineOptions o = synthetic_options(SolveMode::Spp);
  o.fde.exclude = false;
  const MeasurementSet ms = make_set(kSky, bias_on({4}, 60.0));
  WlsFdeEstimator spp(o.fde, thresholds());
  EXPECT_EQ(run(spp, input(ms, o.wls)).status, FixStatus::Unchecked);
  o.fde.exclude = true;
  o.fde.max_exclusions = 0;
  WlsFdeEstimator raim(o.fde, thresholds());
  const Fix f = run(raim, input(ms, o.wls));
  EXPECT_EQ(f.status, FixStatus::Failed);
  EXPECT_EQ(f.reason, FixReason::IntegrityFailed);
}

TEST(ConsensusEstimator, RejectsTwoNlosRanges) {
  const PipelineOptions o = synthetic_options(SolveMode::Robust);
  ConsensusEstimator robust(o.consensus, o.fde, thresholds());
  const MeasurementSet ms = make_set(kSky, bias_on({1, 7}, 80.0));
  const Fix f = run(robust, input(ms, o.wls));
  EXPECT_EQ(f.status, FixStatus::Excluded);
  EXPECT_EQ(f.excluded, 2);
  EXPECT_LT(horizontal_error_m(f), 1e-3);
  // Deterministic: the subsets are drawn from a generator seeded by the epoch.
  ConsensusEstimator fresh(o.consensus, o.fde, thresholds());
  EXPECT_EQ(run(fresh, input(ms, o.wls)).position_m, f.position_m);
}

TEST(TrackingEstimator, FollowsAStaticReceiverStartedByAnyHandedEstimator) {
  const PipelineOptions o = synthetic_options(SolveMode::Track);
  // Started and watched by a RAIM estimator here (Robust in the pipeline): the interface is the same.
  TrackingEstimator track(o.tracking, std::make_unique<WlsFdeEstimator>(o.fde, thresholds()), thresholds());
  const MeasurementSet ms = make_set(kSky);
  Fix f;
  for (int k = 0; k < 10; ++k) {
    f = run(track, input(ms, o.wls, kT0 + static_cast<double>(k)));
    ASSERT_TRUE(f.has_position()) << k;
  }
  EXPECT_EQ(f.status, FixStatus::Valid);
  EXPECT_EQ(f.satellites_used, static_cast<int>(kSky.size()));
  EXPECT_LT(horizontal_error_m(f), 0.01);
  EXPECT_LT(f.velocity_mps.norm(), 0.01);
  EXPECT_GT(f.hpl_m, 0.0);
}

TEST(Estimators, RefuseInvalidOptionsWithAReadableMessage) {
  ConsensusOptions c;
  c.trials = 0;
  try {
    ConsensusEstimator bad(c, WlsFdeOptions{}, thresholds());
    FAIL() << "accepted trials = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("trials"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TrackingEstimator(TrackingEstimatorOptions{}, nullptr, thresholds()), std::invalid_argument);
}

// ----------------------------------------------------------------------------------------- pipeline

TEST(PipelineOptions, DefaultsAreValidAndEachUnitNamesItsBadOption) {
  EXPECT_EQ(PipelineOptions{}.validate(), "");
  auto message = [](auto edit) {
    PipelineOptions o;
    edit(o);
    return o.validate();
  };
  EXPECT_NE(message([](PipelineOptions& o) { o.p_false_alarm = 0.0; }).find("p_false_alarm"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.wls.max_iterations = 0; }).find("max_iterations"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.fde.max_exclusions = -1; }).find("max_exclusions"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.consensus.inlier_sigma = 0.0; }).find("inlier_sigma"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.tracking.filter.iterations = 0; }).find("iterations"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.cn0_reference.quantile = 1.5; }).find("quantile"),
            std::string::npos);
  EXPECT_NE(message([](PipelineOptions& o) { o.build.system_mask = 0; }).find("constellation"),
            std::string::npos);
  PipelineOptions bad;
  bad.p_missed_detection = 2.0;
  EXPECT_THROW(PositioningPipeline{bad}, std::invalid_argument);
}

TEST(PositioningPipeline, SaysWhyAnEpochHasNoFix) {
  PipelineOptions o = synthetic_options(SolveMode::Raim);
  {
    PositioningPipeline p(o);
    EXPECT_EQ(p.solve_measurements(MeasurementSet{}, kT0, 120.0, {}).reason, FixReason::NoMeasurements);
    const Fix f = p.solve_measurements(make_set({kSky[0], kSky[1], kSky[3]}), kT0, 120.0, {});
    EXPECT_EQ(f.status, FixStatus::None);
    EXPECT_EQ(f.reason, FixReason::TooFewSatellites);
    EXPECT_STREQ(to_string(f.reason), "too few satellites above the elevation mask");
    EXPECT_EQ(p.solve_measurements(make_set(kSky), kT0, 120.0, {}).reason, FixReason::Ok);
  }
  {
    o.fde.max_gdop = 0.5;  // below any real GDOP
    PositioningPipeline p(o);
    EXPECT_EQ(p.solve_measurements(make_set(kSky), kT0, 120.0, {}).reason, FixReason::WeakGeometry);
  }
  {
    // RINEX-style observations without any ephemeris in the snapshot.
    PositioningPipeline p(PipelineOptions{});
    const NavStore empty;
    ObsEpoch epoch;
    epoch.time = kT0;
    for (int prn = 1; prn <= 6; ++prn) {
      SatObservation s;
      s.sat = SatId{GnssSystem::Gps, static_cast<std::uint8_t>(prn)};
      s.pseudorange_m = 2.2e7;
      epoch.sats.push_back(s);
    }
    const Fix f = p.solve(epoch, SolveContext{&empty});
    EXPECT_EQ(f.status, FixStatus::None);
    EXPECT_EQ(f.reason, FixReason::NoEphemeris);
    EXPECT_EQ(p.build_counters().no_ephemeris, 6);
    EXPECT_EQ(p.solve(epoch, SolveContext{&empty}).reason, FixReason::DuplicateEpoch);
    epoch.time = kT0 - 1.0;
    EXPECT_EQ(p.solve(epoch, SolveContext{&empty}).reason, FixReason::EpochOutOfOrder);
    EXPECT_EQ(p.duplicate_epochs(), 1);
    EXPECT_EQ(p.out_of_order_epochs(), 1);
  }
}

TEST(Cn0Reference, FollowsTheReceiversQuantileAfterEnoughSamples) {
  MeasurementSet ms = make_set(kSky);
  for (auto& m : ms) m.cn0_dbhz = 45.3;
  Cn0Reference adaptive(Cn0ReferenceOptions{}, 40.0);
  Cn0Reference fixed(Cn0ReferenceOptions{false, 0.9, 0.998, 8.0}, 40.0);
  MeasurementSet few;
  few.push_back(ms[0]);
  adaptive.observe(few);
  EXPECT_EQ(adaptive.reference_dbhz(), 40.0);  // one sample: too little seen yet
  for (int k = 0; k < 5; ++k) {
    adaptive.observe(ms);
    fixed.observe(ms);
  }
  EXPECT_EQ(adaptive.reference_dbhz(), 45.5);  // bin 45, centred
  EXPECT_EQ(fixed.reference_dbhz(), 40.0);
}

TEST(EpochOrder, AdmitsOnlyLaterEpochs) {
  EpochOrder order;
  EXPECT_EQ(order.admit(kT0), EpochOrder::Verdict::Next);
  EXPECT_EQ(order.admit(kT0), EpochOrder::Verdict::Duplicate);
  EXPECT_EQ(order.admit(kT0 - 0.5), EpochOrder::Verdict::OutOfOrder);
  EXPECT_EQ(order.admit(kT0 + 0.5), EpochOrder::Verdict::Next);
  EXPECT_EQ(order.duplicates(), 1);
  EXPECT_EQ(order.out_of_order(), 1);
}

// ------------------------------------------------------------------------- Hong Kong drive, facade

struct Drive {
  NavStore nav_a, nav_b;  // the same files loaded twice: two snapshots
  std::vector<ObsEpoch> epochs;
};

const Drive& hk_drive() {
  static const Drive d = [] {
    Drive r;
    const std::string dir = URBANTOLL_TEST_DATA "/urbannav-hk-tst-2019-drive/";
    for (NavStore* n : {&r.nav_a, &r.nav_b}) {
      read_rinex_nav(dir + "hksc1180.19n", *n);
      read_rinex_nav(dir + "hksc1180.19b", *n);
      n->finalize();
    }
    RinexObsReader reader(dir + "COM3_190428_124409.obs");
    ObsEpoch e;
    while (reader.next(e) && r.epochs.size() < 300) r.epochs.push_back(e);
    return r;
  }();
  return d;
}

class FacadeAndPipeline : public ::testing::TestWithParam<SolveMode> {};

TEST_P(FacadeAndPipeline, GiveIdenticalFixesWithTheSnapshotPassedPerCall) {
  const Drive& d = hk_drive();
  ASSERT_EQ(d.epochs.size(), 300u);
  PositionEngineOptions eo;
  eo.mode = GetParam();
  PositionEngine engine(eo, &d.nav_a);
  PositioningPipeline pipeline(pipeline_options(eo));
  int fixes = 0;
  for (std::size_t k = 0; k < d.epochs.size(); ++k) {
    const Fix a = engine.solve(d.epochs[k]);
    const Fix b = pipeline.solve(d.epochs[k], SolveContext{k % 2 ? &d.nav_a : &d.nav_b});
    ASSERT_EQ(a.status, b.status) << k;
    ASSERT_EQ(a.reason, b.reason) << k;
    ASSERT_EQ(a.position_m, b.position_m) << k;
    ASSERT_EQ(a.hpl_m, b.hpl_m) << k;
    ASSERT_EQ(a.excluded, b.excluded) << k;
    fixes += a.has_position() ? 1 : 0;
  }
  EXPECT_GT(fixes, 280);
  EXPECT_EQ(engine.cn0_reference_dbhz(), pipeline.cn0_reference_dbhz());
  EXPECT_NE(engine.cn0_reference_dbhz(), WlsOptions{}.cn0_ref_dbhz);  // adapted to the u-blox
}

INSTANTIATE_TEST_SUITE_P(AllModes, FacadeAndPipeline,
                         ::testing::Values(SolveMode::Spp, SolveMode::Raim, SolveMode::Robust,
                                           SolveMode::Track),
                         [](const auto& p) { return std::string(to_string(p.param)); });

}  // namespace
}  // namespace urbantoll::gnss
