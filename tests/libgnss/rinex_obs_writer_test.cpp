// Tests of the RINEX 3.03 observation writer: round trip through our reader (values to the
// millimetre, times to 100 ns, LLI, GLONASS channels), exact record layout, and refused input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "gnss/rinex/obs_reader.hpp"
#include "gnss/rinex/obs_writer.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using TempPath = test::TempFile;

SatObservation obs(GnssSystem sys, int prn, double p, double l, double d, double s, std::uint8_t lli = 0) {
  SatObservation o;
  o.sat = SatId{sys, static_cast<std::uint8_t>(prn)};
  o.pseudorange_m = p;
  o.carrier_cycles = l;
  o.doppler_hz = d;
  o.cn0_dbhz = s;
  o.lli = lli;
  return o;
}

RinexObsWriterHeader mixed_header() {
  RinexObsWriterHeader h;
  h.marker_name = "sim-0001";
  h.systems = "GREC";
  h.interval_s = 0.5;
  h.approx_position_m = Eigen::Vector3d(-2419215.8865, 5385498.5603, 2405403.6314);
  h.glonass_slot_frequency = {{1, 1}, {2, -4}, {3, 5}, {4, 6}, {5, 1}, {6, -4}, {7, 5}, {8, 6}, {9, -2}};
  h.comments = {"round trip test"};
  return h;
}

TEST(RinexObsWriter, RoundTripThroughOurReader) {
  RinexObsWriter w(mixed_header());
  ObsEpoch e1;
  e1.time = GpsTime::from_week_tow(2050, 45891.9970000);
  e1.sats.push_back(obs(GnssSystem::Gps, 2, 21600712.022, 113512506.876, 445.146, 27.0));
  e1.sats.push_back(obs(GnssSystem::Gps, 19, 19761890.586, 0.0, -964.165, 26.25));
  e1.sats.push_back(obs(GnssSystem::Glonass, 9, 19876543.21, 106001234.5, -1234.5, 40.0, 1));
  e1.sats.push_back(obs(GnssSystem::Galileo, 11, 24876543.219, 130727000.125, 12.0, 44.0));
  e1.sats.push_back(obs(GnssSystem::Beidou, 28, 22465076.704, 116980000.5, 1714.91, 22.0));
  ObsEpoch e2 = e1;
  e2.time = e1.time + 0.5;
  e2.sats.resize(2);
  w.write(e1);
  w.write(e2);
  TempPath f;
  f.write(w.take());

  RinexObsReader r(f.path());
  EXPECT_DOUBLE_EQ(r.header().version, 3.03);
  EXPECT_EQ(r.header().file_system, 'M');
  EXPECT_EQ(r.header().marker_name, "sim-0001");
  EXPECT_DOUBLE_EQ(r.header().interval_s, 0.5);
  ASSERT_TRUE(r.header().first_obs.has_value());
  EXPECT_NEAR(*r.header().first_obs - e1.time, 0.0, 1e-9);
  EXPECT_EQ(r.header().glonass_slot_frequency.at(9), -2);
  EXPECT_EQ(r.header().obs_types.at('C').front(), "C2I");
  EXPECT_NEAR((r.header().approx_position_m - mixed_header().approx_position_m).norm(), 0.0, 1e-4);

  ObsEpoch back;
  ASSERT_TRUE(r.next(back));
  EXPECT_NEAR(back.time - e1.time, 0.0, 1e-9);
  ASSERT_EQ(back.sats.size(), e1.sats.size());
  for (std::size_t i = 0; i < back.sats.size(); ++i) {
    SCOPED_TRACE(e1.sats[i].sat.to_string());
    EXPECT_EQ(back.sats[i].sat, e1.sats[i].sat);
    EXPECT_NEAR(back.sats[i].pseudorange_m, e1.sats[i].pseudorange_m, 5e-4);
    EXPECT_NEAR(back.sats[i].carrier_cycles, e1.sats[i].carrier_cycles, 5e-4);
    EXPECT_NEAR(back.sats[i].doppler_hz, e1.sats[i].doppler_hz, 5e-4);
    EXPECT_NEAR(back.sats[i].cn0_dbhz, e1.sats[i].cn0_dbhz, 5e-4);
    EXPECT_EQ(back.sats[i].lli, e1.sats[i].lli);
  }
  EXPECT_EQ(back.sats[2].glonass_channel, -2);
  ASSERT_TRUE(r.next(back));
  EXPECT_NEAR(back.time - e2.time, 0.0, 1e-9);
  EXPECT_EQ(back.sats.size(), 2u);
  EXPECT_FALSE(r.next(back));
}

TEST(RinexObsWriter, RecordLayoutIsFixedColumn) {
  RinexObsWriterHeader h;
  h.systems = "G";
  RinexObsWriter w(h);
  ObsEpoch e;
  e.time = GpsTime::from_civil(CivilTime{2010, 7, 1, 0, 0, 30.0});
  e.sats.push_back(obs(GnssSystem::Gps, 5, 20604864.859, 108279273.14, 1759.052, 29.0, 1));
  w.write(e);
  std::istringstream in(w.take());
  std::string line, epoch_line, sat_line;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      EXPECT_EQ(line.size(), 80u) << line;
      if (line.find("END OF HEADER") != std::string::npos) header = false;
      if (line.find("RINEX VERSION / TYPE") != std::string::npos) {
        EXPECT_EQ(line.substr(0, 9), "     3.03");
        EXPECT_EQ(line[20], 'O');
        EXPECT_EQ(line[40], 'G');
      }
    } else if (epoch_line.empty()) {
      epoch_line = line;
    } else {
      sat_line = line;
    }
  }
  EXPECT_EQ(epoch_line, "> 2010 07 01 00 00 30.0000000  0  1");
  EXPECT_EQ(sat_line, "G05  20604864.859   108279273.1401       1759.052          29.000");
}

TEST(RinexObsWriter, SecondsRoundToTheNextMinute) {
  RinexObsWriterHeader h;
  RinexObsWriter w(h);
  ObsEpoch e;
  e.time = GpsTime::from_civil(CivilTime{2019, 4, 28, 12, 59, 59.99999996});
  w.write(e);
  EXPECT_NE(w.text().find("> 2019 04 28 13 00  0.0000000  0  0"), std::string::npos) << w.text();
}

TEST(RinexObsWriter, HeaderOnlyFileIsReadable) {
  RinexObsWriterHeader h;
  h.systems = "GC";
  h.first_obs = GpsTime::from_week_tow(2050, 100.0);
  RinexObsWriter w(h);
  w.finish();
  TempPath f;
  f.write(w.take());
  RinexObsReader r(f.path());
  ObsEpoch e;
  EXPECT_FALSE(r.next(e));
  EXPECT_EQ(r.header().obs_types.size(), 2u);
}

TEST(RinexObsWriter, RefusesWhatItCannotWrite) {
  RinexObsWriterHeader h;
  h.systems = "G";
  RinexObsWriter w(h);
  ObsEpoch e;
  e.time = GpsTime::from_week_tow(2050, 100.0);
  e.sats.push_back(obs(GnssSystem::Beidou, 5, 2.0e7, 0, 0, 30));
  EXPECT_THROW(w.write(e), std::invalid_argument);  // undeclared system
  e.sats.clear();
  e.sats.push_back(obs(GnssSystem::Gps, 5, 2.0e10, 0, 0, 30));
  EXPECT_THROW(w.write(e), std::invalid_argument);  // does not fit F14.3
  e.sats.clear();
  e.sats.push_back(obs(GnssSystem::Gps, 5, 2.0e7, 0, 0, 30));
  w.write(e);
  e.time = e.time - 1.0;
  EXPECT_THROW(w.write(e), std::invalid_argument);  // goes back in time
  RinexObsWriterHeader bad;
  bad.systems = "X";
  EXPECT_THROW(RinexObsWriter{bad}, std::invalid_argument);
}

}  // namespace
}  // namespace urbantoll::gnss
