// Tests of `trench learn`'s learner: synthetic fleets drawn from a known section through the trench
// model (class-conditional C/N0 and least-squares residuals) -> W, H_left, H_right and P recovered;
// too little data -> skipped and counted; the C/N0 law; bad options; passes from fixes.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <stdexcept>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "gnss/urban_trench/visibility_mask.hpp"
#include "tolling/trench/section_learn.hpp"

namespace {

using urbantoll::gnss::predict_signal;
using urbantoll::gnss::SignalClass;
using urbantoll::gnss::StreetSection;
using urbantoll::trench::Cn0Law;
using urbantoll::trench::LearnOptions;
using urbantoll::trench::LearnOutcome;
using urbantoll::trench::SatObservation;
using urbantoll::trench::SectionOrigin;
using urbantoll::trench::SectionRecord;
using urbantoll::trench::SectionSet;

constexpr double kDeg = std::numbers::pi / 180.0;

/// Hand-made uniforms and normals on std::mt19937_64 (whose sequence the standard fixes), so that
/// the draws are the same with every standard library.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : g_(seed) {}
  double uniform() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double a, double b) { return a + (b - a) * uniform(); }
  double normal() {  // Box-Muller
    const double u1 = 1.0 - uniform(), u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }

 private:
  std::mt19937_64 g_;
};

/// The simulator's laws in miniature (docs/sim.md): direct C/N0 32 -> 47 dB-Hz linear in sin(el),
/// 1 dB fading, -7 dB per reflection, not tracked below 20 dB-Hz or when blocked; code noise
/// 10^((40 - C/N0) / 20) m; the solver's weights from its own C/N0 law; its post-fit residuals.
struct Fleet {
  StreetSection truth;
  int passes = 30;
  int epochs_per_pass = 20;
  std::uint64_t seed = 7;
  int first_pass = 0;
  std::vector<SatObservation> draw() const {
    Rng rng(seed);
    std::vector<SatObservation> out;
    std::int64_t epoch_id = static_cast<std::int64_t>(first_pass) * 1000;
    for (int p = 0; p < passes; ++p) {
      const bool reversed = p % 2 == 1;
      const double lateral = (reversed ? 1.0 - truth.lateral_p : truth.lateral_p) + 0.02 * rng.normal();
      struct Sky {
        double az, el;
      };
      std::vector<Sky> sky;
      for (int s = 0; s < 10; ++s)
        sky.push_back({rng.uniform(0.0, 2.0 * std::numbers::pi),
                       std::asin(rng.uniform(std::sin(10.0 * kDeg), std::sin(85.0 * kDeg)))});
      for (int e = 0; e < epochs_per_pass; ++e, ++epoch_id) {
        std::vector<SatObservation> ep;
        std::vector<double> bias, sigma;  // the solver's weights: its own C/N0 law
        for (const Sky& s : sky) {
          const double az = s.az + 0.0005 * e, el = s.el;
          const auto pr = predict_signal(truth, lateral, az, el);
          if (pr.signal_class == SignalClass::Blocked) continue;
          const double cn0 = 32.0 + 15.0 * std::sin(el) + rng.normal() - 7.0 * pr.reflections;
          if (cn0 < 20.0) continue;
          SatObservation o;
          o.azimuth_rad = az;
          o.elevation_rad = el;
          o.cn0_dbhz = std::round(cn0 * 10.0) / 10.0;
          const double weight_sigma = 3.0 * std::pow(10.0, (45.0 - cn0) / 8.0);
          sigma.push_back(std::sqrt(0.18 / (std::sin(el) * std::sin(el)) + weight_sigma * weight_sigma));
          o.used = true;
          o.epoch = epoch_id;
          o.time_s = 1000.0 * (first_pass + p) + e;
          o.pass = first_pass + p;
          o.reversed = reversed;
          const double code = std::pow(10.0, (40.0 - cn0) / 20.0);
          bias.push_back((pr.signal_class == SignalClass::Nlos ? pr.extra_m : 0.0) + code * rng.normal());
          ep.push_back(o);
        }
        const int n = static_cast<int>(ep.size());
        if (n < 5) continue;  // the solver needs redundancy for residuals worth the name
        Eigen::MatrixXd h(n, 4);
        Eigen::VectorXd w(n), b(n);
        for (int i = 0; i < n; ++i) {
          const double ce = std::cos(ep[i].elevation_rad);
          h.row(i) << -ce * std::sin(ep[i].azimuth_rad), -ce * std::cos(ep[i].azimuth_rad),
              -std::sin(ep[i].elevation_rad), 1.0;
          w(i) = 1.0 / (sigma[static_cast<std::size_t>(i)] * sigma[static_cast<std::size_t>(i)]);
          b(i) = bias[static_cast<std::size_t>(i)];
        }
        const Eigen::VectorXd dx =
            (h.transpose() * w.asDiagonal() * h).ldlt().solve(h.transpose() * w.asDiagonal() * b);
        const Eigen::VectorXd r = b - h * dx;
        for (int i = 0; i < n; ++i) {
          ep[i].residual_m = std::round(r(i) * 1000.0) / 1000.0;
          out.push_back(ep[i]);
        }
      }
    }
    return out;
  }
};

StreetSection true_section() {
  StreetSection s;
  s.width_m = 24.0;
  s.height_left_m = 18.0;
  s.height_right_m = 12.0;
  s.lateral_p = 0.65;
  s.lateral_min_p = 0.2;
  s.lateral_max_p = 0.8;
  s.azimuth_rad = 80.0 * kDeg;
  return s;
}

/// What a server knows before learning: the street's line and carriageway, naive W and H.
SectionRecord naive_record(const StreetSection& truth) {
  SectionRecord r;
  r.segment = "test:0";
  r.line_en_m = {{0.0, 0.0}, {100.0 * std::sin(truth.azimuth_rad), 100.0 * std::cos(truth.azimuth_rad)}};
  r.model = truth;
  r.model.width_m = 20.0;
  r.model.height_left_m = r.model.height_right_m = 15.0;
  r.model.lateral_p = 0.5;
  r.model.height_guessed = true;
  return r;
}

const Cn0Law kLaw{32.0, 47.0, 0, 0};

TEST(TrenchLearn, RecoversWidthHeightsAndLateral) {
  const StreetSection truth = true_section();
  const std::vector<SatObservation> obs = Fleet{truth}.draw();
  ASSERT_GT(obs.size(), 2000u);
  const auto fit = urbantoll::trench::fit_section(naive_record(truth), obs, kLaw);
  ASSERT_EQ(fit.outcome, LearnOutcome::Learned);
  EXPECT_EQ(fit.passes, 30);  // (a pass all of whose epochs have < 5 signals would not count)
  // Tolerances: the data are drawn from the trench model itself, so the estimate is off by noise
  // and by what the learner assumes beyond the model: 30 passes of 10 epochs (2 s spacing) of ~6
  // signals leave a jackknife spread of 0.3-1 m, and the learner's allowance for the trench's
  // reflection count being wrong (p_same_reflections 0.8, here it is always right) and for the
  // extra path's share of noise pulls W and H 3-5 % low (over twelve seeds: W 22.4-23.5, H_left
  // 16.1-17.7, H_right 10.9-11.9, P 0.61-0.65). 2 m on W and the heights (8 % of W, two thirds of
  // a coarse step) and 0.05 on P (1.2 m across this street) hold those, and are far from the
  // naive start (W 20, H 15, P 0.5).
  EXPECT_NEAR(fit.width_m, truth.width_m, 2.0);
  EXPECT_NEAR(fit.height_left_m, truth.height_left_m, 2.0);
  EXPECT_NEAR(fit.height_right_m, truth.height_right_m, 2.0);
  EXPECT_NEAR(fit.lateral_p, truth.lateral_p, 0.05);
  EXPECT_GT(fit.width_sigma_m, 0.0);
  EXPECT_LT(fit.width_sigma_m, 3.0);
  EXPECT_GT(fit.height_sigma_m, 0.0);
  EXPECT_LT(fit.height_sigma_m, 3.0);
  EXPECT_GT(fit.gain_per_obs, 0.0);  // better than the naive numbers
  EXPECT_GT(fit.agreement, 0.85);    // the draw's own confusion is ~ 2 % (1 dB fading vs a 5 dB cut)
}

TEST(TrenchLearn, OneHeightForBothSides) {
  StreetSection truth = true_section();
  truth.height_left_m = truth.height_right_m = 16.0;
  LearnOptions o;
  o.per_side_heights = false;
  const auto fit = urbantoll::trench::fit_section(naive_record(truth), Fleet{truth, 20}.draw(), kLaw, o);
  ASSERT_EQ(fit.outcome, LearnOutcome::Learned);
  EXPECT_NEAR(fit.width_m, truth.width_m, 2.0);  // the tolerances of the test above
  EXPECT_NEAR(fit.height_left_m, 16.0, 2.0);
  EXPECT_EQ(fit.height_left_m, fit.height_right_m);
}

TEST(TrenchLearn, SkipsSectionsWithoutEnoughDataAndCountsThem) {
  const StreetSection truth = true_section();
  SectionSet set;
  set.origin = urbantoll::gnss::Geodetic{48.87 * kDeg, 2.35 * kDeg, 80.0};
  for (int i = 0; i < 4; ++i) set.sections.push_back(naive_record(truth));
  set.sections[3].model.height_guessed = false;  // surveyed: not learned with Guessed
  std::vector<std::vector<SatObservation>> by_section(4);
  by_section[0] = Fleet{truth, 12, 20, 1, 0}.draw();    // enough
  by_section[1] = Fleet{truth, 2, 20, 2, 100}.draw();   // 2 passes < 3
  by_section[2] = Fleet{truth, 4, 2, 3, 200}.draw();    // 4 passes, ~4 epochs of signals < 100
  by_section[3] = Fleet{truth, 12, 20, 4, 300}.draw();  // enough, but not selected
  ASSERT_FALSE(by_section[2].empty());
  LearnOptions o;
  o.selection = urbantoll::trench::LearnSelection::Guessed;
  o.threads = 2;
  const auto sum = urbantoll::trench::learn_sections(set, by_section, o, &kLaw);
  EXPECT_EQ(sum.sections, 4);
  EXPECT_EQ(sum.learned, 1);
  EXPECT_EQ(sum.skipped_few_passes, 1);
  EXPECT_EQ(sum.skipped_few_observations, 1);
  EXPECT_EQ(sum.not_selected, 1);
  ASSERT_EQ(sum.fits.size(), 4u);
  EXPECT_EQ(sum.fits[0].outcome, LearnOutcome::Learned);
  EXPECT_EQ(sum.fits[1].outcome, LearnOutcome::FewPasses);
  EXPECT_EQ(sum.fits[2].outcome, LearnOutcome::FewObservations);
  EXPECT_EQ(sum.fits[3].outcome, LearnOutcome::NotSelected);
  EXPECT_EQ(sum.observations_used, sum.fits[0].observations);
  EXPECT_EQ(sum.passes_used, 12);
  // The learned section carries its numbers and origin; the others are as given.
  EXPECT_EQ(set.sections[0].origin, SectionOrigin::Learned);
  EXPECT_EQ(set.sections[0].passes, 12);
  EXPECT_FALSE(set.sections[0].model.height_guessed);
  // 12 passes (not the 30 above): a looser bound; this test is about what is learned and counted.
  EXPECT_NEAR(set.sections[0].model.width_m, truth.width_m, 4.0);
  EXPECT_GT(set.sections[0].model.width_sigma_m, 0.0);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(set.sections[i].origin, SectionOrigin::Manual) << i;
    EXPECT_EQ(set.sections[i].passes, 0) << i;
    EXPECT_EQ(set.sections[i].model.width_m, 20.0) << i;
    EXPECT_EQ(set.sections[i].model.height_left_m, 15.0) << i;
  }
  EXPECT_NE(sum.to_string().find("learned 1"), std::string::npos) << sum.to_string();
  // A size mismatch is refused.
  by_section.pop_back();
  EXPECT_THROW(urbantoll::trench::learn_sections(set, by_section, o, &kLaw), std::invalid_argument);
}

TEST(TrenchLearn, LosLawFromTheUpperQuantile) {
  // A deep street: most low signals are reflected, yet the top decile of each bin is direct.
  StreetSection truth = true_section();
  truth.height_left_m = truth.height_right_m = 25.0;
  const auto obs = Fleet{truth, 30, 10, 11}.draw();
  const Cn0Law law = urbantoll::trench::fit_los_cn0_law(obs);
  EXPECT_GE(law.bins, 5);
  // The 90th percentile of a direct signal with 1 dB fading is 1.3 dB above its mean.
  EXPECT_NEAR(law.at(30.0 * kDeg), 32.0 + 15.0 * 0.5 + 1.3, 1.5);
  EXPECT_NEAR(law.at(80.0 * kDeg), 32.0 + 15.0 * std::sin(80.0 * kDeg) + 1.3, 1.5);
  EXPECT_THROW(urbantoll::trench::fit_los_cn0_law({}), std::invalid_argument);
}

TEST(TrenchLearn, OptionsValidate) {
  EXPECT_EQ(LearnOptions{}.validate(), "");
  const auto message = [](auto change) {
    LearnOptions o;
    change(o);
    return o.validate();
  };
  EXPECT_NE(message([](LearnOptions& o) { o.width_min_m = 0.0; }).find("width"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.height_max_m = -1.0; }).find("height"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.width_step_m = 0.0; }).find("steps"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.width_fine_m = 5.0; }).find("fine"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.min_passes = 0; }).find("min_passes"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.p_looks_nlos_if_los = 0.6; }).find("confusion"),
            std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.los_quantile = 1.0; }).find("los_quantile"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.jackknife_groups = 1; }).find("jackknife"), std::string::npos);
  EXPECT_NE(message([](LearnOptions& o) { o.prior_weight = -1.0; }).find("prior_weight"), std::string::npos);
  LearnOptions bad;
  bad.nlos_deficit_db = 0.0;
  SectionSet set;
  std::vector<std::vector<SatObservation>> none;
  EXPECT_THROW(urbantoll::trench::learn_sections(set, none, bad), std::invalid_argument);
  EXPECT_THROW(urbantoll::trench::fit_section(naive_record(true_section()), {}, kLaw, bad),
               std::invalid_argument);
  EXPECT_EQ(urbantoll::trench::learn_selection_from_string("guessed"),
            urbantoll::trench::LearnSelection::Guessed);
  EXPECT_THROW(urbantoll::trench::learn_selection_from_string("some"), std::invalid_argument);
}

TEST(TrenchLearn, PassesFromFixes) {
  using urbantoll::trench::VehicleEpoch;
  // Two 100 m sections along the east axis, one after the other.
  SectionSet set;
  set.origin = urbantoll::gnss::Geodetic{48.87 * kDeg, 2.35 * kDeg, 80.0};
  for (int k = 0; k < 2; ++k) {
    SectionRecord r;
    r.segment = "s:" + std::to_string(k);
    r.line_en_m = {{100.0 * k, 0.0}, {100.0 * (k + 1), 0.0}};
    r.model.width_m = 20.0;
    set.sections.push_back(r);
  }
  const urbantoll::trench::SectionIndex index(set);
  const auto ecef0 = urbantoll::gnss::geodetic_to_ecef(set.origin);
  const auto at = [&](double e, double n) { return urbantoll::gnss::enu_to_ecef({e, n, 0.0}, ecef0); };
  // Eastwards at 10 m/s through both sections; one stray fix 30 m north at t = 4 s.
  std::vector<VehicleEpoch> east;
  for (int t = 0; t < 20; ++t)
    east.push_back({t, static_cast<double>(t), at(5.0 + 10.0 * t, t == 4 ? 30.0 : 2.0)});
  int next = 10;
  const auto places = urbantoll::trench::assign_passes(index, east, next);
  ASSERT_EQ(places.size(), east.size());
  EXPECT_EQ(next, 12);  // two passes
  EXPECT_EQ(places[0].section, 0);
  EXPECT_EQ(places[0].pass, 10);
  EXPECT_EQ(places[4].section, -1);  // the stray fix is no part of any pass ...
  EXPECT_EQ(places[5].pass, 10);     // ... nor does it cut the pass
  EXPECT_EQ(places[15].section, 1);
  EXPECT_EQ(places[15].pass, 11);
  for (const auto& p : places) EXPECT_FALSE(p.reversed);
  // Westwards: reversed; a gap of a minute ends the pass.
  std::vector<VehicleEpoch> west;
  for (int t = 0; t < 8; ++t) west.push_back({t, t < 4 ? t : 60.0 + t, at(90.0 - 5.0 * t, -2.0)});
  const auto back = urbantoll::trench::assign_passes(index, west, next);
  EXPECT_EQ(next, 14);
  EXPECT_EQ(back[0].pass, 12);
  EXPECT_EQ(back[7].pass, 13);
  for (const auto& p : back) EXPECT_TRUE(p.reversed);
}

}  // namespace
