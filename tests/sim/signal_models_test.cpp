// Tests of the simulator's signal models: random streams, receiver clock process noise, truth
// atmosphere (and that it is not the solver's model), DLL noise and multipath error.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gnss/atmosphere/klobuchar.hpp"
#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/core/constants.hpp"
#include "sim/signal/code_noise.hpp"
#include "sim/signal/multipath_error.hpp"
#include "sim/signal/random.hpp"
#include "sim/signal/receiver_clock.hpp"
#include "sim/signal/signal_strength.hpp"
#include "sim/signal/truth_ionosphere.hpp"
#include "sim/signal/truth_troposphere.hpp"

namespace urbantoll::sim {
namespace {

using gnss::kDegToRad;

TEST(SimRandom, SameSeedSameNumbersAndMomentsRight) {
  Random a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.normal();
    EXPECT_EQ(x, b.normal());
    differs = differs || x != c.normal();
  }
  EXPECT_TRUE(differs);
  Random r(7);
  const int n = 200000;
  double s = 0, s2 = 0, u_min = 1, u_max = 0;
  for (int i = 0; i < n; ++i) {
    const double x = r.normal();
    s += x;
    s2 += x * x;
    const double u = r.uniform();
    u_min = std::min(u_min, u);
    u_max = std::max(u_max, u);
  }
  EXPECT_NEAR(s / n, 0.0, 0.01);
  EXPECT_NEAR(s2 / n, 1.0, 0.01);
  EXPECT_GE(u_min, 0.0);
  EXPECT_LT(u_max, 1.0);
  std::vector<int> hist(5, 0);
  for (int i = 0; i < 50000; ++i) ++hist[static_cast<std::size_t>(r.below(5))];
  for (const int h : hist) EXPECT_NEAR(h, 10000, 400);
  EXPECT_NE(Random::derive_seed(1, 2, 3), Random::derive_seed(1, 2, 4));
  EXPECT_NE(Random::derive_seed(1, 2, 3), Random::derive_seed(1, 3, 3));
}

TEST(SimReceiverClock, ProcessNoiseMatchesTheTwoStateModel) {
  ReceiverClockOptions o;
  o.initial_bias_max_s = 0.0;
  o.initial_drift_sigma_sps = 0.0;
  const double dt = 1.0;
  const int steps = 50, runs = 4000;
  double sb = 0, sd = 0;
  for (int r = 0; r < runs; ++r) {
    Random rng(static_cast<std::uint64_t>(r) + 1);
    ReceiverClock c(o, rng);
    for (int k = 0; k < steps; ++k) c.advance(dt, rng);
    sb += c.bias_s() * c.bias_s();
    sd += c.drift_sps() * c.drift_sps();
  }
  const double t = steps * dt;
  const double q1 = o.h0 / 2, q2 = 2 * gnss::kPi * gnss::kPi * o.h_minus2;
  EXPECT_NEAR(sb / runs / (q1 * t + q2 * t * t * t / 3), 1.0, 0.1);
  EXPECT_NEAR(sd / runs / (q2 * t), 1.0, 0.1);
}

TEST(SimTruthTroposphere, HopfieldZenithAndDiffersFromTheSolversModel) {
  const TruthTroposphere std_atm(SurfaceMeteo{1013.25, 288.15, 0.5});
  // Hopfield dry zenith at standard pressure: 1e-6/5 * 77.64 * 1013.25/288.15 * (40136 + 148.72 * 14.99).
  EXPECT_NEAR(std_atm.zenith_dry_m(), 2.3118, 2e-3);
  EXPECT_GT(std_atm.zenith_wet_m(), 0.05);
  EXPECT_LT(std_atm.zenith_wet_m(), 0.3);
  EXPECT_GT(std_atm.slant_m(10 * kDegToRad), 4.5 * std_atm.slant_m(90 * kDegToRad));
  // A drawn run differs from Saastamoinen + Niell, by centimetres to decimetres.
  const gnss::Geodetic site{22.3 * kDegToRad, 114.2 * kDegToRad, 10.0};
  Random rng(3);
  const TruthTroposphere run(site, TruthTroposphereOptions{}, rng);
  double max_diff = 0;
  for (const double el_deg : {10.0, 20.0, 45.0, 90.0}) {
    const double solver = gnss::tropo_delay_m(site, el_deg * kDegToRad, 118.0);
    const double diff = std::abs(run.slant_m(el_deg * kDegToRad) - solver);
    max_diff = std::max(max_diff, diff);
    EXPECT_LT(diff, 0.2 * solver) << el_deg;
  }
  EXPECT_GT(max_diff, 0.01);
}

TEST(SimTruthIonosphere, ScaledKlobucharWithItsOwnMapping) {
  const gnss::KlobucharCoefficients k = default_klobuchar();
  const gnss::Geodetic rx{22.3 * kDegToRad, 114.2 * kDegToRad, 10.0};
  TruthIonosphereOptions o;
  o.wave_amplitude_m = 0.0;
  o.scale_amplitude = 0.0;
  Random rng(5);
  const TruthIonosphere iono(k, o, rng);
  EXPECT_GE(iono.scale_mean(), o.scale_min);
  EXPECT_LE(iono.scale_mean(), o.scale_max);
  EXPECT_NEAR(iono.mapping(gnss::kPi / 2), 1.0, 1e-12);
  EXPECT_NEAR(iono.mapping(0.0), 1.0 / std::sqrt(1 - std::pow(6371.0 / 6821.0, 2)), 1e-9);
  // At the zenith the truth is the Klobuchar delay times the run's scale.
  const double tow = 3 * 86400.0 + 6 * 3600.0;
  const gnss::AzEl zen{0.0, gnss::kPi / 2};
  const double klob = gnss::klobuchar_gps_delay_m(k, tow, rx, zen);
  EXPECT_NEAR(iono.vertical_l1_m(tow, rx, zen), iono.scale_mean() * klob / (1 + 16 * 0.000027), 1e-3 * klob);
  // Low elevation: the mapping differs from Klobuchar's obliquity (2.8 vs 3.4 at the horizon).
  const gnss::AzEl low{1.0, 10 * kDegToRad};
  const double truth = iono.slant_m(iono.vertical_l1_m(tow, rx, low), low.elevation_rad, gnss::kFreqL1_hz);
  const double solver = gnss::klobuchar_gps_delay_m(k, tow, rx, low);
  EXPECT_GT(std::abs(truth / iono.scale_mean() - solver), 0.01 * solver);
  // B1I is delayed more than L1 by (f_L1 / f_B1)^2.
  EXPECT_NEAR(iono.slant_m(1.0, 0.5, gnss::kFreqB1I_hz) / iono.slant_m(1.0, 0.5, gnss::kFreqL1_hz),
              std::pow(gnss::kFreqL1_hz / gnss::kFreqB1I_hz, 2), 1e-12);
  // The travelling wave moves the delay in time.
  Random rng2(5);
  const TruthIonosphere wavy(k, TruthIonosphereOptions{}, rng2);
  EXPECT_NE(wavy.vertical_l1_m(tow, rx, zen), wavy.vertical_l1_m(tow + 600, rx, zen));
}

TEST(SimCodeNoise, DllFormulaAndChipLengths) {
  DllOptions o;            // d = 0.5, B_L = 0.5 Hz, T = 20 ms
  const double cn0 = 1e4;  // 40 dB-Hz
  const double expect = std::sqrt(0.5 * 0.5 / (2 * cn0) * (1 + 2 / (0.02 * cn0 * 1.5)));
  EXPECT_NEAR(dll_sigma_chips(o, 40.0), expect, 1e-12);
  EXPECT_NEAR(chip_length_m(gnss::GnssSystem::Gps), 293.052, 1e-3);
  EXPECT_NEAR(chip_length_m(gnss::GnssSystem::Beidou), 146.526, 1e-3);
  EXPECT_GT(dll_sigma_m(o, 25.0, gnss::GnssSystem::Gps), 4 * dll_sigma_m(o, 45.0, gnss::GnssSystem::Gps));
  EXPECT_LT(pll_sigma_m(o, 40.0, 0.19), 0.003);
  SignalStrengthOptions s;
  EXPECT_DOUBLE_EQ(direct_cn0_dbhz(s, gnss::kPi / 2), s.cn0_zenith_dbhz);
  EXPECT_DOUBLE_EQ(direct_cn0_dbhz(s, 0.0), s.cn0_horizon_dbhz);
  EXPECT_NEAR(20 * std::log10(reflection_amplitude(s, 2)), -2 * s.reflection_loss_db, 1e-12);
}

TEST(SimMultipath, InPhaseCopyGivesTheClassicLockPoint) {
  // One in-phase copy, delay 0.25 chip, amplitude 0.5, d = 0.5: C(e - d/2) = C(e + d/2) gives
  // 1 + 1.5 e = 1.25 - 1.5 e, e = 1/12 chip.
  const PathCopy in_phase{0.25, 0.5, 0.0};
  EXPECT_NEAR(dll_multipath_error_chips(std::span(&in_phase, 1), 0.5), 1.0 / 12.0, 1e-9);
  const PathCopy out_of_phase{0.25, 0.5, gnss::kPi};
  EXPECT_LT(dll_multipath_error_chips(std::span(&out_of_phase, 1), 0.5), 0.0);
  EXPECT_EQ(dll_multipath_error_chips({}, 0.5), 0.0);
  const PathCopy far{1.3, 0.9, 0.0};  // beyond 1 + d/2: does not reach the correlators
  EXPECT_EQ(dll_multipath_error_chips(std::span(&far, 1), 0.5), 0.0);
  // Narrower correlators see less of the same copy.
  const PathCopy mid{0.6, 0.5, 0.0};
  EXPECT_LT(std::abs(dll_multipath_error_chips(std::span(&mid, 1), 0.1)),
            std::abs(dll_multipath_error_chips(std::span(&mid, 1), 0.5)));
}

TEST(SimMultipath, ErrorIsBoundedForAnyCopies) {
  Random rng(11);
  for (int i = 0; i < 2000; ++i) {
    PathCopy c[3];
    double tau_max = 0;
    for (auto& p : c) {
      p = PathCopy{rng.uniform(0.0, 1.5), rng.uniform(0.0, 0.9), rng.uniform(0.0, 2 * gnss::kPi)};
      if (p.delay_chips < 1.25) tau_max = std::max(tau_max, p.delay_chips);
    }
    const double e = dll_multipath_error_chips(c, 0.5);
    ASSERT_TRUE(std::isfinite(e));
    ASSERT_LE(std::abs(e), 0.25 + tau_max + 1e-12);
  }
  const PathCopy destructive{0.0001, 0.9, gnss::kPi};
  EXPECT_NEAR(prompt_amplitude(std::span(&destructive, 1)), 0.1, 1e-3);
}

}  // namespace
}  // namespace urbantoll::sim
