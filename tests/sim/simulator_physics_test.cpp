// Physics of the simulator's observations: under open sky every satellite above the horizon is
// LOS, each pseudorange decomposes into an independently computed geometric range plus the
// modelled terms, a solver applying the broadcast clocks recovers the truth to < 1 cm on
// noise-free output, labels agree with the ray tracer, and the same seed gives the same epochs.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/solver/measurement_builder.hpp"
#include "gnss/solver/wls.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim_test_maps.hpp"

namespace urbantoll::sim {
namespace {

const std::string kBrdc = std::string(URBANTOLL_TEST_DATA) + "/rtklib-static-2005/brdc1820.10n";
constexpr double kC = gnss::kSpeedOfLight_mps;

const gnss::NavStore& brdc() {
  static const gnss::NavStore store = [] {
    gnss::NavStore s;
    gnss::read_rinex_nav(kBrdc, s);
    s.finalize();
    return s;
  }();
  return store;
}

SimulatorOptions base_options() {
  SimulatorOptions o;
  o.start = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 1, 0, 0.0});
  o.duration_s = 20;
  o.rate_hz = 2;
  o.vehicles = 3;
  o.seed = 17;
  return o;
}

/// Geometric range by brute force: emission time iterated on the broadcast orbit itself, the
/// satellite rotated into the reception frame.
struct Direct {
  double range_m = 0;
  double clock_s = 0;
  double el_rad = 0;
};
Direct direct_range(const gnss::NavStore& nav, gnss::SatId sat, const gnss::GpsTime& t_rx,
                    const gnss::Ecef& rx) {
  double tau = 0.07;
  gnss::SatState st;
  for (int i = 0; i < 6; ++i) {
    st = *nav.state(sat, t_rx - tau);
    const double a = gnss::kWgs84OmegaE_radps * tau;
    const Eigen::Vector3d p(std::cos(a) * st.position_m.x() + std::sin(a) * st.position_m.y(),
                            -std::sin(a) * st.position_m.x() + std::cos(a) * st.position_m.y(),
                            st.position_m.z());
    tau = (p - rx).norm() / kC;
  }
  Direct d;
  d.range_m = tau * kC;
  d.clock_s = st.clock_bias_s;
  d.el_rad = gnss::azimuth_elevation(rx, gnss::ecef_to_geodetic(rx), st.position_m).elevation_rad;
  return d;
}

TEST(SimPhysics, OpenSkyAllLosAndRangesDecompose) {
  const map::CityMap city = testing::square_loop();
  const RayTracer tracer(city.buildings);
  Simulator sim(city, tracer, brdc(), base_options());
  std::vector<VehicleEpoch> epochs;
  std::size_t checked = 0;
  while (sim.next(epochs)) {
    for (const VehicleEpoch& e : epochs) {
      int above = 0, above_loose = 0;
      for (const gnss::SatId s : brdc().satellites()) {
        if (!brdc().state(s, e.truth.reception_time - 0.07)) continue;
        const double el = direct_range(brdc(), s, e.truth.reception_time, e.truth.position_m).el_rad;
        above += el > 0.5 * gnss::kDegToRad;
        above_loose += el > -0.5 * gnss::kDegToRad;
      }
      EXPECT_GE(static_cast<int>(e.obs.sats.size()), above);
      EXPECT_LE(static_cast<int>(e.obs.sats.size()), above_loose);
      ASSERT_EQ(e.obs.sats.size(), e.labels.size());
      EXPECT_NEAR(e.truth.reception_time - e.obs.time, -e.truth.clock_bias_s, 1e-12);
      for (std::size_t i = 0; i < e.obs.sats.size(); ++i) {
        const auto& o = e.obs.sats[i];
        const SatLabel& l = e.labels[i];
        EXPECT_EQ(l.cls, SignalClass::Los);
        EXPECT_EQ(o.sat, l.sat);
        const Direct d = direct_range(brdc(), o.sat, e.truth.reception_time, e.truth.position_m);
        EXPECT_NEAR(l.geometric_range_m, d.range_m, 1e-4) << o.sat.to_string();
        EXPECT_NEAR(l.sat_clock_s, d.clock_s, 1e-12);
        const double model = l.geometric_range_m +
                             kC * (e.truth.clock_bias_s - l.sat_clock_s + l.group_delay_s) + l.iono_m +
                             l.tropo_m + l.multipath_m + l.noise_m;
        EXPECT_NEAR(o.pseudorange_m - model, 0.0, 1e-6);
        EXPECT_GT(l.tropo_m, 2.0);
        EXPECT_LT(l.tropo_m, 3.0 / std::sin(std::max(l.elevation_rad, 0.0) + 2.0 * gnss::kDegToRad));
        EXPECT_GE(l.iono_m, 0.0);
        EXPECT_LT(l.iono_m, 40.0);
        EXPECT_EQ(l.multipath_m, 0.0);
        EXPECT_LT(std::abs(l.noise_m), 10.0);
        EXPECT_GE(o.cn0_dbhz, 25.0);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 40u * 3u * 8u);
}

TEST(SimPhysics, SolverRecoversTruthFromNoiseFreeOutput) {
  const map::CityMap city = testing::square_loop();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o = base_options();
  o.noise = false;
  o.atmosphere = false;
  o.multipath = false;
  Simulator sim(city, tracer, brdc(), o);
  gnss::WlsOptions w;
  w.iono = gnss::IonoModel::None;
  w.troposphere = false;
  w.weighting = gnss::WeightModel::Uniform;
  w.model_variances = false;
  w.elevation_mask_rad = 0.0;
  std::vector<VehicleEpoch> epochs;
  double worst_m = 0;
  int solved = 0;
  while (sim.next(epochs)) {
    for (const VehicleEpoch& e : epochs) {
      gnss::MeasurementSet ms;
      gnss::build_measurements(e.obs, &brdc(), gnss::MeasurementBuilderOptions{}, ms);
      const gnss::WlsSolution s = gnss::solve_wls(ms, w, e.obs.time.tow_s(), 182.0, Eigen::Vector3d::Zero());
      ASSERT_TRUE(s.valid);
      worst_m = std::max(worst_m, (s.position_m - e.truth.position_m).norm());
      EXPECT_NEAR(s.clock_m[0], kC * e.truth.clock_bias_s, 0.01);
      ++solved;
    }
  }
  EXPECT_EQ(solved, 40 * 3);
  EXPECT_LT(worst_m, 0.01);
  RecordProperty("worst_error_m", std::to_string(worst_m));
}

TEST(SimPhysics, DopplerIsTheRangeRate) {
  const map::CityMap city = testing::square_loop();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o = base_options();
  o.noise = false;
  o.atmosphere = false;
  o.rate_hz = 10;
  o.vehicles = 1;
  o.receiver_clock = false;  // its white frequency noise is not in the Doppler (an average over the epoch)
  // Away from 01:00, where the nearest broadcast record changes (the broadcast orbits of two
  // records differ by centimetres to decimetres: the truth follows the record the solver picks).
  o.start = o.start + 600.0;
  Simulator sim(city, tracer, brdc(), o);
  std::vector<VehicleEpoch> prev, cur;
  sim.next(prev);
  int n = 0;
  while (sim.next(cur)) {
    // The heading turns at once at a junction: the mean of the end-point Dopplers is not the mean
    // range rate over that interval.
    if (cur[0].truth.segment != prev[0].truth.segment) {
      prev = cur;
      continue;
    }
    // Carrier-phase rate over 0.1 s (no slips in open sky) against the mean Doppler.
    for (std::size_t i = 0; i < cur[0].obs.sats.size(); ++i) {
      for (std::size_t j = 0; j < prev[0].obs.sats.size(); ++j) {
        const auto& a = prev[0].obs.sats[j];
        const auto& b = cur[0].obs.sats[i];
        if (a.sat != b.sat || b.lli) continue;
        const double dt = cur[0].obs.time - prev[0].obs.time;
        const double phase_rate = (b.carrier_cycles - a.carrier_cycles) / dt;
        EXPECT_NEAR(-phase_rate, 0.5 * (a.doppler_hz + b.doppler_hz), 0.05)
            << b.sat.to_string() << " t " << cur[0].obs.time.tow_s() << " v "
            << prev[0].truth.velocity_enu_mps.transpose() << " -> "
            << cur[0].truth.velocity_enu_mps.transpose();
        ++n;
      }
    }
    prev = cur;
  }
  EXPECT_GT(n, 1000);
}

TEST(SimPhysics, LabelsAgreeWithTheRayTracer) {
  const map::CityMap city = testing::loop_with_wall();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o = base_options();
  o.route = {"loop:0", "loop:1"};
  Simulator sim(city, tracer, brdc(), o);
  std::vector<VehicleEpoch> epochs;
  int counts[3] = {0, 0, 0};
  int with_mp_error = 0;
  while (sim.next(epochs)) {
    for (const VehicleEpoch& e : epochs) {
      for (std::size_t i = 0; i < e.labels.size(); ++i) {
        const SatLabel& l = e.labels[i];
        const Eigen::Vector3d u(std::sin(l.azimuth_rad) * std::cos(l.elevation_rad),
                                std::cos(l.azimuth_rad) * std::cos(l.elevation_rad),
                                std::sin(l.elevation_rad));
        const TraceResult tr = tracer.trace(e.truth.enu_m, u);
        ++counts[static_cast<int>(l.cls)];
        if (tr.los) {
          EXPECT_EQ(l.cls, tr.n_paths > 0 ? SignalClass::Multipath : SignalClass::Los);
          // The DLL error is bounded by d/2 plus the longest delay within the correlators' reach.
          const double chip_m = 293.052;
          double reach_m = 0;
          for (int k = 0; k < tr.n_paths; ++k)
            if (tr.paths[static_cast<std::size_t>(k)].extra_m < 1.25 * chip_m)
              reach_m = std::max(reach_m, tr.paths[static_cast<std::size_t>(k)].extra_m);
          EXPECT_LE(std::abs(l.multipath_m), 0.25 * chip_m + reach_m + 1e-6);
          if (tr.n_paths == 0) {
            EXPECT_EQ(l.multipath_m, 0.0);
          }
          if (l.multipath_m != 0.0) ++with_mp_error;
        } else {
          ASSERT_GT(tr.n_paths, 0) << "a blocked satellite was tracked";
          EXPECT_EQ(l.cls, SignalClass::Nlos);
          EXPECT_NEAR(l.extra_m, tr.paths[0].extra_m, 1e-6);
          EXPECT_EQ(l.reflections, tr.paths[0].reflections);
          const double model = l.geometric_range_m + l.extra_m +
                               kC * (e.truth.clock_bias_s - l.sat_clock_s + l.group_delay_s) + l.iono_m +
                               l.tropo_m + l.multipath_m + l.noise_m;
          EXPECT_NEAR(e.obs.sats[i].pseudorange_m - model, 0.0, 1e-6);
        }
      }
    }
  }
  EXPECT_GT(counts[0], 0);
  EXPECT_GT(counts[1], 0);
  EXPECT_GT(counts[2], 0);
  EXPECT_GT(with_mp_error, 0);
}

TEST(SimPhysics, SameSeedSameEpochsOtherSeedOthers) {
  const map::CityMap city = testing::loop_with_wall();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o = base_options();
  Simulator a(city, tracer, brdc(), o), b(city, tracer, brdc(), o);
  o.seed = 18;
  Simulator c(city, tracer, brdc(), o);
  std::vector<VehicleEpoch> ea, eb, ec;
  bool differs = false;
  while (a.next(ea)) {
    ASSERT_TRUE(b.next(eb));
    ASSERT_TRUE(c.next(ec));
    for (std::size_t v = 0; v < ea.size(); ++v) {
      ASSERT_EQ(ea[v].obs.sats.size(), eb[v].obs.sats.size());
      EXPECT_EQ(ea[v].truth.position_m, eb[v].truth.position_m);
      for (std::size_t i = 0; i < ea[v].obs.sats.size(); ++i) {
        EXPECT_EQ(ea[v].obs.sats[i].pseudorange_m, eb[v].obs.sats[i].pseudorange_m);
        EXPECT_EQ(ea[v].obs.sats[i].carrier_cycles, eb[v].obs.sats[i].carrier_cycles);
      }
      differs = differs || ea[v].truth.position_m != ec[v].truth.position_m;
    }
  }
  EXPECT_TRUE(differs);
}

TEST(SimPhysics, BadOptionsAreRefused) {
  const map::CityMap city = testing::square_loop();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o = base_options();
  o.rate_hz = 20;
  EXPECT_THROW(Simulator(city, tracer, brdc(), o), std::invalid_argument);
  o = base_options();
  o.vehicles = 0;
  EXPECT_THROW(Simulator(city, tracer, brdc(), o), std::invalid_argument);
  o = base_options();
  o.route = {"loop:0", "nowhere:1"};
  EXPECT_THROW(Simulator(city, tracer, brdc(), o), std::invalid_argument);
}

}  // namespace
}  // namespace urbantoll::sim
