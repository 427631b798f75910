// RAIM on synthetic geometry built here: chi-square global test, Baarda normalised residuals and
// slope protection levels against the projection matrices computed in the test, fault detection
// and exclusion through PositionEngine, and the meaning of a protection level (an undetectable
// bias never moves the fix beyond it).
#include "gnss/integrity/raim.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/integrity/chi_square.hpp"
#include "gnss/solver/position_engine.hpp"
#include "gnss/solver/wls.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using test::Frame;
using test::hong_kong;
using test::satellite_at;
using test::SatSpec;
constexpr double kDeg = kDegToRad;

// Ten GPS and three BeiDou satellites over Hong Kong (tests/support).
const test::Sky kSky = test::hong_kong_sky();
constexpr double kSigma = 1.5;

MeasurementSet make_set(const Frame& f, const std::vector<double>& bias_m) {
  MeasurementSet ms;
  for (std::size_t i = 0; i < kSky.size(); ++i) {
    const auto& s = kSky[i];
    Measurement m;
    m.sat = SatId{s.sys, static_cast<std::uint8_t>(s.prn)};
    m.sat_position_m = satellite_at(f, s.az_deg, s.el_deg);
    m.range_m = (m.sat_position_m - f.rx).norm() + (s.sys == GnssSystem::Beidou ? -700.0 : 3000.0) +
                (i < bias_m.size() ? bias_m[i] : 0.0);
    m.carrier_freq_hz = kFreqL1_hz;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

std::vector<double> bias_on(std::size_t k, double b) {
  std::vector<double> v(kSky.size(), 0.0);
  v[k] = b;
  return v;
}

WlsOptions plain_options() { return test::plain_wls_options(kSigma); }

// Independent linear algebra of the weighted model, in ENU.
struct Model {
  Eigen::MatrixXd h, w, k, s;  // design, weight, gain (HtWH)^-1 HtW, residual projector I - HK
};
Model model(const std::vector<double>& sigmas) {
  const auto n = static_cast<Eigen::Index>(kSky.size());
  Model m;
  m.h = Eigen::MatrixXd::Zero(n, 5);
  m.w = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& s = kSky[static_cast<std::size_t>(i)];
    const double az = s.az_deg * kDeg, el = s.el_deg * kDeg;
    m.h(i, 0) = -std::cos(el) * std::sin(az);
    m.h(i, 1) = -std::cos(el) * std::cos(az);
    m.h(i, 2) = -std::sin(el);
    m.h(i, s.sys == GnssSystem::Beidou ? 4 : 3) = 1.0;
    m.w(i, i) = 1.0 / (sigmas[static_cast<std::size_t>(i)] * sigmas[static_cast<std::size_t>(i)]);
  }
  m.k = (m.h.transpose() * m.w * m.h).inverse() * m.h.transpose() * m.w;
  m.s = Eigen::MatrixXd::Identity(n, n) - m.h * m.k;
  return m;
}
std::vector<double> uniform_sigmas() { return std::vector<double>(kSky.size(), kSigma); }

Eigen::Vector3d enu_error(const Frame& f, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = p - f.rx;
  return {f.e.dot(d), f.n.dot(d), f.u.dot(d)};
}

TEST(Raim, GlobalTestOnCleanData) {
  const Frame& f = hong_kong();
  const WlsSolution s = solve_wls(make_set(f, {}), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
  ASSERT_TRUE(s.valid);
  const GlobalTest t = global_test(s, 1e-3);
  EXPECT_EQ(t.dof, 13 - 5);
  EXPECT_NEAR(t.threshold, 26.124, 1e-3);  // chi2 0.999 quantile, 8 dof (table)
  EXPECT_TRUE(t.passed);
  EXPECT_LT(t.statistic, 1e-9);
}

TEST(Raim, BiasedSatelliteFailsTestAndHasLargestNormalizedResidual) {
  const Frame& f = hong_kong();
  const Model m = model(uniform_sigmas());
  for (std::size_t k = 0; k < kSky.size(); ++k) {
    const WlsSolution s =
        solve_wls(make_set(f, bias_on(k, 100.0)), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
    ASSERT_TRUE(s.valid);
    const GlobalTest t = global_test(s, 1e-3);
    EXPECT_FALSE(t.passed) << k;
    // Noise-free: v = S b e_k and SSE = b^2 S_kk / sigma^2.
    const auto kk = static_cast<Eigen::Index>(k);
    EXPECT_NEAR(t.statistic, 100.0 * 100.0 * m.s(kk, kk) / (kSigma * kSigma), 1e-3 * t.statistic) << k;
    const auto w = normalized_residuals(s);
    ASSERT_EQ(w.size(), kSky.size());
    std::size_t worst = 0;
    for (std::size_t r = 1; r < w.size(); ++r)
      if (w[r] > w[worst]) worst = r;
    EXPECT_EQ(s.row_index[static_cast<int>(worst)], static_cast<int>(k)) << k;
    for (std::size_t r = 0; r < w.size(); ++r) {
      const auto rr = static_cast<Eigen::Index>(s.row_index[static_cast<int>(r)]);
      const double v = m.s(rr, kk) * 100.0;
      EXPECT_NEAR(s.residuals(static_cast<Eigen::Index>(r)), v, 1e-3 * 100.0) << k << " " << r;
      const double expected = std::fabs(v) / (kSigma * std::sqrt(m.s(rr, rr)));
      EXPECT_NEAR(w[r], expected, 1e-4 * std::max(1.0, expected)) << k << " " << r;
    }
  }
}

PositionEngineOptions engine_options(SolveMode mode) {
  PositionEngineOptions o;
  o.mode = mode;
  o.wls = plain_options();
  o.p_false_alarm = 1e-3;
  o.p_missed_detection = 1e-3;
  return o;
}

TEST(Raim, EngineExcludesExactlyTheFaultySatellite) {
  const Frame& f = hong_kong();
  const GpsTime time = GpsTime::from_week_tow(2051, 45873.997);
  for (std::size_t k = 0; k < kSky.size(); ++k) {
    PositionEngine engine(engine_options(SolveMode::Raim), nullptr);
    const MeasurementSet ms = make_set(f, bias_on(k, 100.0));
    const Fix fix = engine.solve_measurements(ms, time, 118.5);
    ASSERT_EQ(fix.status, FixStatus::Excluded) << k;
    ASSERT_EQ(fix.excluded, 1) << k;
    ASSERT_EQ(fix.excluded_sats.size(), 1u);
    EXPECT_EQ(fix.excluded_sats[0], ms[k].sat) << k;
    EXPECT_LT((fix.position_m - f.rx).norm(), 1e-3) << k;
    EXPECT_EQ(fix.satellites_used, static_cast<int>(kSky.size()) - 1);
    EXPECT_GT(fix.hpl_m, 0.0);
    EXPECT_GT(fix.vpl_m, 0.0);
    ASSERT_EQ(fix.sat_results.size(), kSky.size());
    for (std::size_t i = 0; i < kSky.size(); ++i) EXPECT_EQ(fix.sat_results[i].excluded, i == k);
  }
}

TEST(Raim, EngineWithNoiseStillFindsTheFault) {
  const Frame& f = hong_kong();
  std::mt19937 rng(42u);
  std::normal_distribution<double> noise(0.0, kSigma);
  int correct = 0;
  for (int trial = 0; trial < 26; ++trial) {
    const std::size_t k = static_cast<std::size_t>(trial) % kSky.size();
    std::vector<double> b = bias_on(k, 100.0);
    for (auto& x : b) x += noise(rng);
    PositionEngine engine(engine_options(SolveMode::Raim), nullptr);
    const MeasurementSet ms = make_set(f, b);
    const Fix fix = engine.solve_measurements(ms, GpsTime::from_week_tow(2051, 1000.0 + trial), 118.5);
    ASSERT_TRUE(fix.status == FixStatus::Excluded) << trial;
    ASSERT_GE(fix.excluded_sats.size(), 1u);
    bool found = false;
    for (const auto& s : fix.excluded_sats) found = found || s == ms[k].sat;
    EXPECT_TRUE(found) << trial;
    correct += fix.excluded == 1 && found ? 1 : 0;
    EXPECT_LT((fix.position_m - f.rx).norm(), 15.0) << trial;
  }
  EXPECT_EQ(correct, 26);
}

TEST(Raim, EngineStatusWithoutFault) {
  const Frame& f = hong_kong();
  const MeasurementSet ms = make_set(f, {});
  PositionEngine raim(engine_options(SolveMode::Raim), nullptr);
  const Fix a = raim.solve_measurements(ms, GpsTime::from_week_tow(2051, 0.0), 118.0);
  EXPECT_EQ(a.status, FixStatus::Valid);
  EXPECT_EQ(a.excluded, 0);
  EXPECT_GT(a.hpl_m, 0.0);
  EXPECT_LT((a.position_m - f.rx).norm(), 1e-3);
  PositionEngine spp(engine_options(SolveMode::Spp), nullptr);
  const Fix b =
      spp.solve_measurements(make_set(f, bias_on(0, 100.0)), GpsTime::from_week_tow(2051, 0.0), 118.0);
  EXPECT_EQ(b.status, FixStatus::Unchecked);  // no integrity check, no exclusion
  EXPECT_EQ(b.excluded, 0);
  EXPECT_EQ(b.hpl_m, 0.0);
  EXPECT_GT((b.position_m - f.rx).norm(), 1.0);
}

TEST(Raim, SlopeProtectionLevelsMatchIndependentComputation) {
  const Frame& f = hong_kong();
  for (WeightModel wm : {WeightModel::Uniform, WeightModel::Elevation}) {
    WlsOptions o = plain_options();
    o.weighting = wm;
    if (wm == WeightModel::Elevation) o.sigma0_m = WlsOptions{}.sigma0_m;
    const WlsSolution s = solve_wls(make_set(f, {}), o, 0.0, 1.0, Eigen::Vector3d::Zero());
    ASSERT_TRUE(s.valid);
    std::vector<double> sig;
    for (const auto& sp : kSky) {
      // RTKLIB law, as pinned in wls_test: 0.3^2 (1 + 1 / sin(el))
      sig.push_back(wm == WeightModel::Uniform ? kSigma
                                               : std::sqrt(0.09 * (1.0 + 1.0 / std::sin(sp.el_deg * kDeg))));
    }
    const Model m = model(sig);
    for (double p_md : {1e-3, 1e-7}) {
      const GlobalTest t = global_test(s, 1e-3);
      const ProtectionLevels pl = slope_protection_levels(s, t, p_md);
      ASSERT_TRUE(pl.available);
      const double sqrt_lambda = std::sqrt(noncentrality_for_missed_detection(t.threshold, t.dof, p_md));
      double hmax = 0, vmax = 0;
      for (Eigen::Index i = 0; i < m.h.rows(); ++i) {
        const double scale = sig[static_cast<std::size_t>(i)] / std::sqrt(m.s(i, i));
        hmax = std::max(hmax, std::hypot(m.k(0, i), m.k(1, i)) * scale);
        vmax = std::max(vmax, std::fabs(m.k(2, i)) * scale);
      }
      EXPECT_NEAR(pl.hpl_m, hmax * sqrt_lambda, 1e-6 * pl.hpl_m);
      EXPECT_NEAR(pl.vpl_m, vmax * sqrt_lambda, 1e-6 * pl.vpl_m);
      EXPECT_GT(pl.vpl_m, 0.0);
    }
  }
}

TEST(Raim, UndetectableBiasStaysWithinProtectionLevels) {
  // For each satellite the largest bias the global test cannot see is b = sigma sqrt(T / S_kk).
  // Just below it the test passes and the position error (K_k b) must stay below HPL/VPL; just
  // above it the test must fail.
  const Frame& f = hong_kong();
  const Model m = model(uniform_sigmas());
  const double threshold = chi_square_quantile(1.0 - 1e-3, 8);
  for (std::size_t k = 0; k < kSky.size(); ++k) {
    const auto kk = static_cast<Eigen::Index>(k);
    const double b_det = kSigma * std::sqrt(threshold / m.s(kk, kk));
    const WlsSolution s =
        solve_wls(make_set(f, bias_on(k, 0.98 * b_det)), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
    ASSERT_TRUE(s.valid);
    const GlobalTest t = global_test(s, 1e-3);
    EXPECT_TRUE(t.passed) << k;
    const ProtectionLevels pl = slope_protection_levels(s, t, 1e-3);
    const Eigen::Vector3d err = enu_error(f, s.position_m);
    EXPECT_LT(std::hypot(err.x(), err.y()), pl.hpl_m) << k;
    EXPECT_LT(std::fabs(err.z()), pl.vpl_m) << k;
    // the error is the projection of the bias, as computed here
    EXPECT_NEAR(std::hypot(err.x(), err.y()), std::hypot(m.k(0, kk), m.k(1, kk)) * 0.98 * b_det, 1e-3) << k;
    const WlsSolution s2 =
        solve_wls(make_set(f, bias_on(k, 1.02 * b_det)), plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero());
    EXPECT_FALSE(global_test(s2, 1e-3).passed) << k;
  }
}

TEST(Raim, NoRedundancyNoProtectionLevel) {
  const Frame& f = hong_kong();
  MeasurementSet ms = make_set(f, {});
  StaticVector<bool, kMaxSatsPerEpoch> on;
  for (std::size_t i = 0; i < ms.size(); ++i) on.push_back(i < 4 || i == 10);  // 5 rows, 5 unknowns
  const WlsSolution s = solve_wls(ms, plain_options(), 0.0, 1.0, Eigen::Vector3d::Zero(), &on);
  ASSERT_TRUE(s.valid);
  const GlobalTest t = global_test(s, 1e-3);
  EXPECT_EQ(t.dof, 0);
  EXPECT_FALSE(t.passed);
  EXPECT_TRUE(std::isinf(t.threshold));
  EXPECT_FALSE(slope_protection_levels(s, t, 1e-3).available);
}

}  // namespace
}  // namespace urbantoll::gnss
