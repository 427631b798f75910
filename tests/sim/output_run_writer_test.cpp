// Tests of the simulator's run writer: the RINEX files read back (with our reader) to the
// in-memory epochs, truth.csv reads as an eval truth file, labels.csv has one row per observation,
// the map files are written, and route.csv holds the road each vehicle drove.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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

std::vector<std::vector<std::string>> read_csv_rows(const std::filesystem::path& p, std::string* header) {
  std::ifstream f(p);
  std::vector<std::vector<std::string>> rows;
  std::string line;
  if (std::getline(f, line) && header) *header = line + "\n";
  while (std::getline(f, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cols.push_back(c);
    rows.push_back(cols);
  }
  return rows;
}

std::string file_bytes(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

TEST(SimOutput, RouteFilesHoldTheRoadDriven) {
  const auto base = std::filesystem::temp_directory_path() / ("sim_route_test_" + std::to_string(::getpid()));
  std::filesystem::remove_all(base);
  gnss::NavStore nav;
  gnss::read_rinex_nav(std::string(URBANTOLL_TEST_DATA) + "/rtklib-static-2005/brdc1820.10n", nav);
  const map::CityMap city = testing::square_loop(150.0);
  const RayTracer tracer(city.buildings);
  const auto run = [&](std::uint64_t seed, const std::string& name,
                       std::vector<std::vector<VehicleEpoch>>* all,
                       std::vector<std::vector<DrivenPiece>>* driven) {
    SimulatorOptions o;
    o.start = gnss::GpsTime::from_civil(gnss::CivilTime{2010, 7, 1, 2, 0, 0.5});
    o.duration_s = 90;
    o.vehicles = 3;
    o.seed = seed;
    o.noise = false;
    Simulator sim(city, tracer, nav, o);
    RunWriterOptions wo;
    wo.dir = base / name;
    RunWriter writer(wo, city, sim.vehicle_ids());
    std::vector<VehicleEpoch> epochs;
    while (sim.next(epochs)) {
      writer.write(epochs);
      if (all) all->push_back(epochs);
    }
    for (std::size_t v = 0; v < sim.vehicle_ids().size(); ++v) {
      writer.write_route(v, sim.driven(v), sim.options().start);
      if (driven) driven->push_back(sim.driven(v));
    }
    writer.finish();
  };
  std::vector<std::vector<VehicleEpoch>> all;
  std::vector<std::vector<DrivenPiece>> driven;
  run(3, "a", &all, &driven);
  run(3, "b", nullptr, nullptr);
  run(4, "c", nullptr, nullptr);
  // Deterministic for a seed; another seed drives elsewhere.
  EXPECT_EQ(file_bytes(base / "a" / "route.csv"), file_bytes(base / "b" / "route.csv"));
  EXPECT_NE(file_bytes(base / "a" / "route.csv"), file_bytes(base / "c" / "route.csv"));

  std::string header;
  const auto rows = read_csv_rows(base / "a" / "route.csv", &header);
  EXPECT_EQ(header, kRouteCsvHeader);
  std::size_t at = 0;
  for (std::size_t v = 0; v < 3; ++v) {
    const auto& pieces = driven[v];
    ASSERT_GE(pieces.size(), 2u);  // 90 s on a 150 m square: round at least one corner
    std::string vh;
    const auto own = read_csv_rows(base / "a" / (vehicle_id(v) + ".route.csv"), &vh);
    EXPECT_EQ(vh, kRouteCsvHeader);
    ASSERT_EQ(own.size(), pieces.size());
    for (std::size_t k = 0; k < pieces.size(); ++k, ++at) {
      ASSERT_LT(at, rows.size());
      const auto& r = rows[at];
      ASSERT_EQ(r.size(), 8u);
      EXPECT_EQ(r, own[k]);
      EXPECT_EQ(r[0], vehicle_id(v));
      EXPECT_EQ(r[1], city.segments[pieces[k].segment].id);
      EXPECT_NEAR(std::stod(r[2]), pieces[k].from_m, 5e-4);
      EXPECT_NEAR(std::stod(r[3]), pieces[k].to_m, 5e-4);
      const gnss::GpsTime t0 = gnss::GpsTime::from_week_tow(std::stoi(r[4]), std::stod(r[5]));
      const gnss::GpsTime t1 = gnss::GpsTime::from_week_tow(std::stoi(r[6]), std::stod(r[7]));
      EXPECT_NEAR(t0 - all[0][v].truth.epoch_time, pieces[k].start_s, 1e-6);
      EXPECT_NEAR(t1 - all[0][v].truth.epoch_time, pieces[k].end_s, 1e-6);
    }
    // Every truth epoch lies on the piece driven at its time, at its along position.
    for (const auto& ep : all) {
      const VehicleTruth& t = ep[v].truth;
      const double ts = t.epoch_time - all[0][v].truth.epoch_time;
      std::size_t k = 0;
      while (k + 1 < pieces.size() && pieces[k].end_s < ts - 1e-9) ++k;
      const auto& p = pieces[k];
      EXPECT_EQ(p.segment, t.segment) << vehicle_id(v) << " at " << ts;
      const auto& g = city.segments[p.segment];
      const Eigen::Vector2d a = city.nodes[g.from_node].en_m, b = city.nodes[g.to_node].en_m;
      const double s = std::clamp((t.enu_m.head<2>() - a).dot((b - a).normalized()), 0.0, g.length_m);
      EXPECT_GE(s, std::min(p.from_m, p.to_m) - 0.01) << vehicle_id(v) << " at " << ts;
      EXPECT_LE(s, std::max(p.from_m, p.to_m) + 0.01) << vehicle_id(v) << " at " << ts;
    }
    // The route ends where the last epoch's truth stands (up to the receiver-clock shift, mm).
    const VehicleTruth& last = all.back()[v].truth;
    const auto& g = city.segments[pieces.back().segment];
    const Eigen::Vector2d a = city.nodes[g.from_node].en_m, b = city.nodes[g.to_node].en_m;
    EXPECT_NEAR(std::clamp((last.enu_m.head<2>() - a).dot((b - a).normalized()), 0.0, g.length_m),
                pieces.back().to_m, 0.01);
    EXPECT_NEAR(pieces.back().end_s, last.epoch_time - all[0][v].truth.epoch_time, 1e-6);
  }
  EXPECT_EQ(at, rows.size());
  std::filesystem::remove_all(base);
}

}  // namespace
}  // namespace urbantoll::sim
