// Weighted least squares on synthetic geometry built here: a receiver at a known point, GPS,
// BeiDou and QZSS satellites on a 26 560 km sphere at chosen azimuth/elevation, exact pseudoranges.
// Checks position and per-system clocks, DOPs against (H^T H)^-1 computed here, the elevation mask,
// under-determined sets, the `enabled` mask, the Earth-rotation correction (ranges generated in
// the emission frame with an independent rotation) and the chi-square statistics of the SSE.
#include "gnss/solver/wls.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "gnss/core/constants.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using test::Frame;
using test::make_frame;
using test::satellite_at;
using test::SatSpec;
constexpr double kDeg = kDegToRad;

const std::vector<SatSpec> kSky = {
    {GnssSystem::Gps, 1, 0.0, 75.0},       {GnssSystem::Gps, 3, 45.0, 30.0},
    {GnssSystem::Gps, 8, 100.0, 50.0},     {GnssSystem::Gps, 11, 160.0, 20.0},
    {GnssSystem::Gps, 14, 210.0, 65.0},    {GnssSystem::Gps, 17, 270.0, 15.0},
    {GnssSystem::Gps, 22, 320.0, 40.0},    {GnssSystem::Beidou, 6, 30.0, 55.0},
    {GnssSystem::Beidou, 12, 130.0, 35.0}, {GnssSystem::Beidou, 29, 240.0, 25.0},
    {GnssSystem::Qzss, 2, 190.0, 70.0},
};

constexpr double kGpsClock_m = 12345.678;
constexpr double kBdsClock_m = -4321.0;

double clock_of(GnssSystem s) { return s == GnssSystem::Beidou ? kBdsClock_m : kGpsClock_m; }

MeasurementSet make_set(const Frame& f, const std::vector<SatSpec>& sky) {
  MeasurementSet ms;
  for (const auto& s : sky) {
    Measurement m;
    m.sat = SatId{s.sys, static_cast<std::uint8_t>(s.prn)};
    m.sat_position_m = satellite_at(f, s.az_deg, s.el_deg);
    m.range_m = (m.sat_position_m - f.rx).norm() + clock_of(s.sys);
    m.carrier_freq_hz = s.sys == GnssSystem::Beidou ? kFreqB1I_hz : kFreqL1_hz;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

WlsOptions plain_options() { return test::plain_wls_options(); }

const Frame& munich() {
  static const Frame f = make_frame(48.137, 11.575, 519.0);
  return f;
}

TEST(Wls, RecoversPositionAndPerSystemClocks) {
  const Frame& f = munich();
  const MeasurementSet ms = make_set(f, kSky);
  for (const Eigen::Vector3d& start :
       {Eigen::Vector3d::Zero().eval(), (f.rx + Eigen::Vector3d(80e3, -50e3, 30e3)).eval()}) {
    const WlsSolution s = solve_wls(ms, plain_options(), 45873.997, 118.5, start);
    ASSERT_TRUE(s.valid);
    EXPECT_LT((s.position_m - f.rx).norm(), 1e-3);
    EXPECT_NEAR(s.clock_m[static_cast<int>(GnssSystem::Gps)], kGpsClock_m, 1e-3);
    EXPECT_NEAR(s.clock_m[static_cast<int>(GnssSystem::Beidou)], kBdsClock_m, 1e-3);
    // QZSS has no clock of its own: it shares (and reports) the GPS clock.
    EXPECT_EQ(s.clock_m[static_cast<int>(GnssSystem::Qzss)], s.clock_m[static_cast<int>(GnssSystem::Gps)]);
    EXPECT_EQ(s.unknowns, 5);
    EXPECT_EQ(s.clock_systems,
              (1u << static_cast<int>(GnssSystem::Gps)) | (1u << static_cast<int>(GnssSystem::Beidou)));
    EXPECT_EQ(s.used, static_cast<int>(ms.size()));
    EXPECT_LT(s.weighted_sse, 1e-6);
    ASSERT_EQ(s.results.size(), ms.size());
    for (std::size_t i = 0; i < ms.size(); ++i) {
      EXPECT_TRUE(s.results[i].used);
      EXPECT_LT(std::fabs(s.results[i].residual_m), 1e-3);
      EXPECT_NEAR(s.results[i].elevation_rad, kSky[i].el_deg * kDeg, 1e-8);
      EXPECT_NEAR(s.results[i].azimuth_rad, kSky[i].az_deg * kDeg, 1e-8);
    }
  }
}

TEST(Wls, WorksAtOtherPlacesAndWithoutBeidou) {
  for (const Frame& f : {make_frame(-33.87, 151.21, 58.0), make_frame(0.0, -78.5, 2850.0),
                         make_frame(78.2, 15.6, -20.0), make_frame(22.3, 114.18, 6.6)}) {
    std::vector<SatSpec> gps_only;
    for (const auto& s : kSky)
      if (s.sys == GnssSystem::Gps) gps_only.push_back(s);
    const WlsSolution s =
        solve_wls(make_set(f, gps_only), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
    ASSERT_TRUE(s.valid);
    EXPECT_LT((s.position_m - f.rx).norm(), 1e-3);
    EXPECT_EQ(s.unknowns, 4);
    EXPECT_NEAR(s.clock_m[static_cast<int>(GnssSystem::Gps)], kGpsClock_m, 1e-3);
    EXPECT_EQ(s.clock_m[static_cast<int>(GnssSystem::Beidou)], 0.0);
  }
}

TEST(Wls, QzssSharesTheGpsClock) {
  // QZSS ranges carrying a clock 50 m different from GPS cannot be absorbed by a separate clock:
  // they show up as residuals (the design of a shared clock).
  const Frame& f = munich();
  MeasurementSet ms = make_set(f, kSky);
  for (auto& m : ms)
    if (m.sat.system == GnssSystem::Qzss) m.range_m += 50.0;
  const WlsSolution s = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.unknowns, 5);
  EXPECT_GT(s.weighted_sse, 100.0);
}

// Unit-weight (H^T H)^-1 with H in ENU: rows [-los_enu, clock one-hot].
Eigen::MatrixXd cofactor_enu(const std::vector<SatSpec>& sky, int& clocks) {
  std::vector<int> groups;
  auto group = [](GnssSystem s) { return s == GnssSystem::Qzss ? GnssSystem::Gps : s; };
  for (const auto& s : sky) {
    const int g = static_cast<int>(group(s.sys));
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  clocks = static_cast<int>(groups.size());
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(sky.size()), 3 + clocks);
  for (std::size_t i = 0; i < sky.size(); ++i) {
    const double az = sky[i].az_deg * kDeg, el = sky[i].el_deg * kDeg;
    const auto r = static_cast<Eigen::Index>(i);
    h(r, 0) = -std::cos(el) * std::sin(az);
    h(r, 1) = -std::cos(el) * std::cos(az);
    h(r, 2) = -std::sin(el);
    const int g = static_cast<int>(group(sky[i].sys));
    h(r, 3 + (std::find(groups.begin(), groups.end(), g) - groups.begin())) = 1.0;
  }
  return (h.transpose() * h).inverse();
}

TEST(Wls, DopsMatchIndependentComputation) {
  const Frame& f = munich();
  int clocks = 0;
  const Eigen::MatrixXd q = cofactor_enu(kSky, clocks);
  ASSERT_EQ(clocks, 2);
  const double gdop = std::sqrt(q.trace());
  const double pdop = std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));
  const double hdop = std::sqrt(q(0, 0) + q(1, 1));
  const double vdop = std::sqrt(q(2, 2));
  for (WeightModel w : {WeightModel::Uniform, WeightModel::Elevation}) {
    WlsOptions o = plain_options();
    o.weighting = w;  // DOPs are unit-weight whatever the weighting
    const WlsSolution s = solve_wls(make_set(f, kSky), o, 0.0, 1.0, Eigen::Vector3d::Zero());
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.dops.gdop, gdop, 1e-6 * gdop);
    EXPECT_NEAR(s.dops.pdop, pdop, 1e-6 * pdop);
    EXPECT_NEAR(s.dops.hdop, hdop, 1e-6 * hdop);
    EXPECT_NEAR(s.dops.vdop, vdop, 1e-6 * vdop);
  }
  // Covariance with uniform sigma: sigma^2 (H^T H)^-1 (position block, ENU).
  WlsOptions o = plain_options();
  o.sigma0_m = 2.5;
  const WlsSolution s = solve_wls(make_set(f, kSky), o, 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  const Eigen::Matrix3d expected = 2.5 * 2.5 * q.topLeftCorner<3, 3>();
  EXPECT_LT((s.position_cov_enu - expected).norm(), 1e-6 * expected.norm());
}

TEST(Wls, ElevationWeightingFollowsRtklibLaw) {
  // RTKLIB single mode (err = 100 x 0.003 m per term): sigma^2 = 0.3^2 + 0.3^2 / sin(el).
  const Frame& f = munich();
  WlsOptions o = plain_options();
  o.weighting = WeightModel::Elevation;
  o.sigma0_m = WlsOptions{}.sigma0_m;
  const WlsSolution s = solve_wls(make_set(f, kSky), o, 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  for (std::size_t i = 0; i < kSky.size(); ++i) {
    const double el = kSky[i].el_deg * kDeg;
    const double var = 0.09 + 0.09 / std::sin(el);
    EXPECT_NEAR(s.results[i].sigma_m * s.results[i].sigma_m, var, 1e-9) << i;
  }
}

TEST(Wls, ElevationMaskDropsLowSatellite) {
  const Frame& f = munich();
  std::vector<SatSpec> sky = kSky;
  sky.push_back({GnssSystem::Gps, 30, 75.0, 5.0});    // below the 10 deg mask, and 500 m wrong
  sky.push_back({GnssSystem::Gps, 31, 290.0, 10.5});  // just above the mask, correct
  MeasurementSet ms = make_set(f, sky);
  ms[sky.size() - 2].range_m += 500.0;
  const WlsSolution s = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  EXPECT_LT((s.position_m - f.rx).norm(), 1e-3);
  EXPECT_TRUE(s.results[sky.size() - 2].below_mask);
  EXPECT_FALSE(s.results[sky.size() - 2].used);
  EXPECT_FALSE(s.results[sky.size() - 1].below_mask);
  EXPECT_TRUE(s.results[sky.size() - 1].used);
  EXPECT_EQ(s.used, static_cast<int>(sky.size()) - 1);
  for (int r = 0; r < static_cast<int>(s.row_index.size()); ++r)
    EXPECT_NE(s.row_index[r], static_cast<int>(sky.size()) - 2);
  // Without the mask the bad satellite pulls the solution away (so the check above can fail).
  WlsOptions o = plain_options();
  o.elevation_mask_rad = 0.0;
  const WlsSolution all = solve_wls(ms, o, 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(all.valid);
  EXPECT_GT((all.position_m - f.rx).norm(), 10.0);
  EXPECT_EQ(all.used, static_cast<int>(sky.size()));
}

TEST(Wls, MaskedSatellitesChangeNothing) {
  // Satellites below the mask carry no information: the solution with them must be the solution
  // without them, including the unknown count (hence the RAIM redundancy) and the DOPs. Here the
  // only BeiDou satellite is below the mask.
  const Frame& f = munich();
  std::vector<SatSpec> gps;
  for (const auto& s : kSky)
    if (s.sys == GnssSystem::Gps) gps.push_back(s);
  std::vector<SatSpec> with_low = gps;
  with_low.push_back({GnssSystem::Beidou, 9, 150.0, 4.0});
  const WlsSolution a = solve_wls(make_set(f, gps), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  const WlsSolution b = solve_wls(make_set(f, with_low), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(a.valid);
  ASSERT_TRUE(b.valid);
  EXPECT_TRUE(b.results[with_low.size() - 1].below_mask);
  EXPECT_LT((b.position_m - f.rx).norm(), 1e-3);
  EXPECT_EQ(b.used, a.used);
  EXPECT_EQ(b.used - b.unknowns, a.used - a.unknowns)
      << "redundancy differs: unknowns " << b.unknowns << " vs " << a.unknowns;
  EXPECT_NEAR(b.dops.gdop, a.dops.gdop, 1e-9) << "GDOP with a masked-out system";
  EXPECT_NEAR(b.dops.pdop, a.dops.pdop, 1e-9);
}

TEST(Wls, TooFewSatellites) {
  const Frame& f = munich();
  auto solve = [&](const std::vector<SatSpec>& sky) {
    return solve_wls(make_set(f, sky), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  };
  const std::vector<SatSpec> g3 = {kSky[0], kSky[1], kSky[2]};
  const std::vector<SatSpec> g4 = {kSky[0], kSky[1], kSky[2], kSky[4]};
  const std::vector<SatSpec> g3c1 = {kSky[0], kSky[1], kSky[2], kSky[7]};
  const std::vector<SatSpec> g4c1 = {kSky[0], kSky[1], kSky[2], kSky[4], kSky[7]};
  EXPECT_FALSE(solve({}).valid);
  EXPECT_FALSE(solve(g3).valid);
  EXPECT_FALSE(solve(g3c1).valid);  // 4 rows, 5 unknowns
  const WlsSolution s4 = solve(g4);
  ASSERT_TRUE(s4.valid);  // exactly determined
  EXPECT_LT((s4.position_m - f.rx).norm(), 1e-3);
  const WlsSolution s5 = solve(g4c1);
  ASSERT_TRUE(s5.valid);
  EXPECT_LT((s5.position_m - f.rx).norm(), 1e-3);
  EXPECT_NEAR(s5.clock_m[static_cast<int>(GnssSystem::Beidou)], kBdsClock_m, 1e-3);
  // Four satellites of which one is below the mask: three rows for four unknowns.
  std::vector<SatSpec> low = g3;
  low.push_back({GnssSystem::Gps, 30, 75.0, 4.0});
  EXPECT_FALSE(solve(low).valid);
}

TEST(Wls, EnabledMaskSwitchesMeasurementsOff) {
  const Frame& f = munich();
  MeasurementSet ms = make_set(f, kSky);
  ms[3].range_m += 1000.0;
  StaticVector<bool, kMaxSatsPerEpoch> on;
  for (std::size_t i = 0; i < ms.size(); ++i) on.push_back(i != 3);
  const WlsSolution s = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero(), &on);
  ASSERT_TRUE(s.valid);
  EXPECT_LT((s.position_m - f.rx).norm(), 1e-3);
  EXPECT_EQ(s.used, static_cast<int>(ms.size()) - 1);
  EXPECT_FALSE(s.results[3].used);
  EXPECT_NEAR(s.results[3].residual_m, 1000.0, 1e-3);  // reported at the final estimate
  // Without the mask the 1 km error is spread into the solution.
  EXPECT_GT((solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero()).position_m - f.rx).norm(),
            50.0);

  // Switching off every BeiDou satellite removes the BeiDou clock unknown.
  StaticVector<bool, kMaxSatsPerEpoch> no_bds;
  for (std::size_t i = 0; i < ms.size(); ++i) no_bds.push_back(kSky[i].sys != GnssSystem::Beidou && i != 3);
  const WlsSolution g = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero(), &no_bds);
  ASSERT_TRUE(g.valid);
  EXPECT_EQ(g.unknowns, 4);
  EXPECT_EQ(g.clock_systems & (1u << static_cast<int>(GnssSystem::Beidou)), 0u);
  EXPECT_LT((g.position_m - f.rx).norm(), 1e-3);
  EXPECT_EQ(g.used, 7);
}

TEST(Wls, EarthRotationCorrection) {
  // Satellite positions given in the ECEF frame of emission time: the receiver frame has turned
  // by omega * tau during the flight. Exact light-time geometry built here with Eigen's rotation.
  const Frame& f = munich();
  MeasurementSet ms;
  for (const auto& s : kSky) {
    const Eigen::Vector3d in_reception = satellite_at(f, s.az_deg, s.el_deg);
    const double tau = (in_reception - f.rx).norm() / kSpeedOfLight_mps;
    // A direction fixed in inertial space has coordinates rotated back by the frame's turn.
    const Eigen::Vector3d in_emission =
        Eigen::AngleAxisd(kWgs84OmegaE_radps * tau, Eigen::Vector3d::UnitZ()) * in_reception;
    Measurement m;
    m.sat = SatId{s.sys, static_cast<std::uint8_t>(s.prn)};
    m.sat_position_m = in_emission;
    m.range_m = kSpeedOfLight_mps * tau + clock_of(s.sys);
    m.carrier_freq_hz = kFreqL1_hz;
    m.atmosphere_corrected = true;
    m.sat_in_reception_frame = false;
    ms.push_back(m);
  }
  const WlsSolution s = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  // The solver takes tau from the emission-frame distance, not the true one; the difference is
  // far below a millimetre.
  EXPECT_LT((s.position_m - f.rx).norm(), 1e-3);
  EXPECT_NEAR(s.clock_m[static_cast<int>(GnssSystem::Gps)], kGpsClock_m, 1e-3);

  // The effect is real: ignoring it (claiming reception frame) misplaces the receiver by metres.
  MeasurementSet wrong = ms;
  for (auto& m : wrong) m.sat_in_reception_frame = true;
  const WlsSolution w = solve_wls(wrong, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(w.valid);
  EXPECT_GT((w.position_m - f.rx).norm(), 10.0);  // ~24 m here
}

TEST(Wls, WeightedSseFollowsChiSquare) {
  // Gaussian range noise of sigma with weights 1/sigma^2: E[SSE] = n - unknowns, and the scatter
  // of the ENU error matches the reported covariance.
  const Frame& f = munich();
  const MeasurementSet clean = make_set(f, kSky);
  WlsOptions o = plain_options();
  o.sigma0_m = 2.0;
  std::mt19937 rng(7u);
  std::normal_distribution<double> noise(0.0, 2.0);
  constexpr int kTrials = 4000;
  const int dof = static_cast<int>(kSky.size()) - 5;
  double sse_sum = 0.0;
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  const Eigen::Matrix3d r =
      (Eigen::Matrix3d() << f.e.transpose(), f.n.transpose(), f.u.transpose()).finished();
  for (int t = 0; t < kTrials; ++t) {
    MeasurementSet ms = clean;
    for (auto& m : ms) m.range_m += noise(rng);
    const WlsSolution s = solve_wls(ms, o, 0.0, 1.0, f.rx + Eigen::Vector3d(10.0, 10.0, 10.0));
    ASSERT_TRUE(s.valid);
    ASSERT_EQ(s.used - s.unknowns, dof);
    sse_sum += s.weighted_sse;
    const Eigen::Vector3d d = r * (s.position_m - f.rx);
    scatter += d * d.transpose();
    cov = s.position_cov_enu;
  }
  const double mean_sse = sse_sum / kTrials;
  // standard error of the mean: sqrt(2 dof / trials) = 0.9 %
  EXPECT_NEAR(mean_sse, dof, 0.04 * dof);
  scatter /= kTrials;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(scatter(k, k), cov(k, k), 0.1 * cov(k, k)) << k;
}

}  // namespace
}  // namespace urbantoll::gnss
