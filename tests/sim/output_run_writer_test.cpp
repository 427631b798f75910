// Tests of the simulator's run writer: the RINEX files read back (with our reader) to the
// in-memory epochs, truth.csv reads as an eval truth file, labels.csv has one row per observation,
// and the map files are written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "gnss/eval/truth.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "sim/output/run_writer.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "sim/simulator/simulator.hpp"
#include "sim_test_maps.hpp"

namespace urbantoll::sim {
namespace {

std::size_t count_lines(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::size_t n = 0;
  std::string line;
  while (std::getline(f, line)) ++n;
  return n;
}

TEST(SimOutput, FilesReadBackToTheEpochs) {
  const auto dir = std::filesystem::temp_directory_path() / ("sim_output_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  gnss::NavStore nav;
  gnss::read_rinex_nav(std::string(URBANTOLL_TEST_DATA) + "/rtklib-static-2005/brdc1820.10n", nav);
  const map::CityMap city = testing::loop_with_wall();
  const RayTracer tracer(city.buildings);
  SimulatorOptions o;
  o.start = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 2, 0, 0.5});
  o.duration_s = 10;
  o.rate_hz = 5;
  o.vehicles = 2;
  Simulator sim(city, tracer, nav, o);
  RunWriterOptions wo;
  wo.dir = dir;
  wo.interval_s = 0.2;
  RunWriter writer(wo, city, sim.vehicle_ids());
  std::vector<std::vector<VehicleEpoch>> all;
  std::vector<VehicleEpoch> epochs;
  std::size_t labels = 0;
  while (sim.next(epochs)) {
    writer.write(epochs);
    all.push_back(epochs);
    for (const auto& e : epochs) labels += e.labels.size();
  }
  writer.finish();
  ASSERT_EQ(all.size(), 50u);

  for (std::size_t v = 0; v < 2; ++v) {
    gnss::RinexObsReader r(dir / (vehicle_id(v) + ".obs"));
    EXPECT_EQ(r.header().marker_name, vehicle_id(v));
    gnss::ObsEpoch back;
    for (const auto& ep : all) {
      const VehicleEpoch& e = ep[v];
      ASSERT_TRUE(r.next(back));
      EXPECT_NEAR(back.time - e.obs.time, 0.0, 1e-7);
      ASSERT_EQ(back.sats.size(), e.obs.sats.size());
      for (std::size_t i = 0; i < back.sats.size(); ++i) {
        EXPECT_EQ(back.sats[i].sat, e.obs.sats[i].sat);
        EXPECT_NEAR(back.sats[i].pseudorange_m, e.obs.sats[i].pseudorange_m, 5e-4);
        EXPECT_NEAR(back.sats[i].carrier_cycles, e.obs.sats[i].carrier_cycles, 5e-4);
        EXPECT_NEAR(back.sats[i].doppler_hz, e.obs.sats[i].doppler_hz, 5e-4);
        EXPECT_EQ(back.sats[i].lli, e.obs.sats[i].lli);
      }
    }
    EXPECT_FALSE(r.next(back));
    const gnss::Truth t = gnss::Truth::load(dir / (vehicle_id(v) + ".truth.csv"), gnss::TruthFormat::Csv);
    const gnss::TruthPoint* p = t.at(all[7][v].truth.epoch_time.tow_s(), 0.01);
    ASSERT_NE(p, nullptr);
    EXPECT_LT((p->position_m - all[7][v].truth.position_m).norm(), 1e-3);
  }
  EXPECT_EQ(count_lines(dir / "truth.csv"), 1 + 2 * 50u);
  EXPECT_EQ(count_lines(dir / "labels.csv"), 1 + labels);
  EXPECT_GT(std::filesystem::file_size(dir / "roads.geojson"), 100u);
  EXPECT_GT(std::filesystem::file_size(dir / "buildings.geojson"), 100u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace urbantoll::sim
