// Tests of the RINEX observation reader: values from the real files in tests/data, synthetic files
// for the format corners, and malformed inputs (each must raise ParseError at the right line).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "gnss/rinex/obs_reader.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

const std::string kData = URBANTOLL_TEST_DATA;
const std::string kDrive2019 = kData + "/urbannav-hk-tst-2019-drive/COM3_190428_124409.obs";
const std::string kStatic2020 = kData + "/urbannav-hk-tst-2020-static/2020_06_03_TST_03.obs";
const std::string kRtklib0759 = kData + "/rtklib-static-2005/07590920.05o";
const std::string kRtklib3040 = kData + "/rtklib-static-2005/30400920.05o";

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

/// First n lines of a file, without line terminators (CR stripped).
std::vector<std::string> first_lines(const std::string& path, std::size_t n) {
  std::vector<std::string> out;
  std::istringstream in(slurp(path));
  std::string line;
  while (out.size() < n && std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    out.push_back(line);
  }
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l + "\n";
  return s;
}

using test::TempFile;

std::vector<ObsEpoch> read_all(const std::filesystem::path& path, RinexObsOptions options = {}) {
  RinexObsReader reader(path, options);
  std::vector<ObsEpoch> epochs;
  ObsEpoch e;
  while (reader.next(e)) epochs.push_back(e);
  return epochs;
}

/// Reads the whole content; returns the line of the ParseError (checking that it names the file),
/// or -1 when the content parsed fine. Any other exception fails the test.
long error_line(const std::string& content, std::string* message = nullptr) {
  TempFile f(content);
  try {
    read_all(f.path());
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), f.path().string());
    EXPECT_NE(std::string(e.what()).find(f.path().string() + ":" + std::to_string(e.line()) + ": "),
              std::string::npos);
    if (message != nullptr) *message = e.what();
    return e.line();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception type: " << e.what();
  }
  return -1;
}

const SatObservation* find_sat(const ObsEpoch& e, GnssSystem sys, int prn) {
  for (const auto& s : e.sats) {
    if (s.sat.system == sys && s.sat.prn == prn) return &s;
  }
  return nullptr;
}

std::map<GnssSystem, int> count_per_system(const std::vector<ObsEpoch>& epochs) {
  std::map<GnssSystem, int> n;
  for (const auto& e : epochs) {
    for (const auto& s : e.sats) ++n[s.sat.system];
  }
  return n;
}

// Fixed-column builders for synthetic files.
std::string hdr(std::string content, const std::string& label) {
  content.resize(60, ' ');
  return content + label + "\n";
}
std::string obs(double v, char lli = ' ', char ssi = ' ') {
  char b[40];
  std::snprintf(b, sizeof b, "%14.3f%c%c", v, lli, ssi);
  return b;
}
const std::string kNoObs(16, ' ');

CivilTime civil(int y, int mo, int d, int h, int mi, double s) { return CivilTime{y, mo, d, h, mi, s}; }

// ------------------------------------------------------------------------------------ real files

TEST(RinexObsReal, Drive2019Rinex303HeaderAndFirstEpoch) {
  RinexObsReader reader(kDrive2019);
  const RinexObsHeader& h = reader.header();
  EXPECT_DOUBLE_EQ(h.version, 3.03);
  EXPECT_EQ(h.file_system, 'M');
  EXPECT_EQ(h.marker_name, "");
  EXPECT_DOUBLE_EQ(h.approx_position_m.x(), -2419215.8865);
  EXPECT_DOUBLE_EQ(h.approx_position_m.y(), 5385498.5603);
  EXPECT_DOUBLE_EQ(h.approx_position_m.z(), 2405403.6314);
  EXPECT_EQ(h.obs_types.size(), 5u);
  EXPECT_EQ(h.obs_types.at('G'), (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C"}));
  EXPECT_EQ(h.obs_types.at('C'), (std::vector<std::string>{"C2I", "L2I", "D2I", "S2I"}));
  ASSERT_TRUE(h.first_obs.has_value());
  EXPECT_EQ(*h.first_obs, GpsTime::from_civil(civil(2019, 4, 28, 12, 44, 33.997)));
  EXPECT_EQ(h.time_system, 'G');
  EXPECT_EQ(h.leap_seconds, -1);
  EXPECT_TRUE(h.glonass_slot_frequency.empty());  // "  0 ... GLONASS SLOT / FRQ #"
  EXPECT_EQ(reader.line_number(), 27);

  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(reader.line_number(), 36);
  EXPECT_EQ(e.flag, 0);
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2019, 4, 28, 12, 44, 33.997)));
  EXPECT_EQ(e.time.week(), 2051);
  EXPECT_NEAR(e.time.tow_s(), 45873.997, 1e-9);
  EXPECT_NEAR(e.stamp_s, 45873.997, 1e-9);
  EXPECT_TRUE(e.gps_time_valid);
  ASSERT_EQ(e.sats.size(), 8u);
  // Line 29: "G 2  21600712.022   113512506.8763        445.146          27.000"
  EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Gps, 2}));
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 21600712.022);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 113512506.876);
  EXPECT_EQ(e.sats[0].lli, 3);
  EXPECT_DOUBLE_EQ(e.sats[0].doppler_hz, 445.146);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 27.0);
  EXPECT_FALSE(e.sats[0].has_sat_position);
  // Line 31: "G19  19761890.586                3       -964.165          26.000": no carrier, LLI 3.
  const SatObservation* g19 = find_sat(e, GnssSystem::Gps, 19);
  ASSERT_NE(g19, nullptr);
  EXPECT_DOUBLE_EQ(g19->pseudorange_m, 19761890.586);
  EXPECT_EQ(g19->carrier_cycles, 0.0);
  EXPECT_EQ(g19->lli, 3);
  EXPECT_DOUBLE_EQ(g19->doppler_hz, -964.165);
  // Line 35: "C11  22238239.302                3      -1212.376          20.000" (B1I = C2I in 3.03).
  const SatObservation* c11 = find_sat(e, GnssSystem::Beidou, 11);
  ASSERT_NE(c11, nullptr);
  EXPECT_DOUBLE_EQ(c11->pseudorange_m, 22238239.302);
  EXPECT_DOUBLE_EQ(c11->doppler_hz, -1212.376);
  EXPECT_DOUBLE_EQ(c11->cn0_dbhz, 20.0);
  EXPECT_EQ(e.sats[7].sat, (SatId{GnssSystem::Beidou, 28}));
  EXPECT_DOUBLE_EQ(e.sats[7].pseudorange_m, 22465076.704);
}

TEST(RinexObsReal, Drive2019Rinex303AllEpochs) {
  // grep -c '^>' COM3_190428_124409.obs  -> 1760 (all flag 0).
  RinexObsReader reader(kDrive2019);
  ObsEpoch e;
  std::vector<ObsEpoch> epochs;
  while (reader.next(e)) epochs.push_back(e);
  ASSERT_EQ(epochs.size(), 1760u);
  EXPECT_EQ(reader.skipped_events(), 0u);
  EXPECT_EQ(reader.bytes_read(), std::filesystem::file_size(kDrive2019));
  EXPECT_EQ(reader.line_number(), 27933);
  const auto n = count_per_system(epochs);
  EXPECT_EQ(n.size(), 2u);
  EXPECT_EQ(n.at(GnssSystem::Gps), 11811);
  EXPECT_EQ(n.at(GnssSystem::Beidou), 14335);
  // Last epoch, line 27921: "> 2019  4 28 13 13 53.0010000  0 12".
  const ObsEpoch& last = epochs.back();
  EXPECT_EQ(last.time, GpsTime::from_civil(civil(2019, 4, 28, 13, 13, 53.001)));
  ASSERT_EQ(last.sats.size(), 12u);
  const SatObservation* c4 = find_sat(last, GnssSystem::Beidou, 4);
  ASSERT_NE(c4, nullptr);
  EXPECT_DOUBLE_EQ(c4->pseudorange_m, 38746227.603);
  EXPECT_DOUBLE_EQ(c4->carrier_cycles, 201761745.113);
  EXPECT_EQ(c4->lli, 2);
  EXPECT_DOUBLE_EQ(c4->cn0_dbhz, 33.0);
  for (std::size_t i = 1; i < epochs.size(); ++i) ASSERT_LT(epochs[i - 1].time, epochs[i].time);
}

TEST(RinexObsReal, Static2020Rinex302FiveSystems) {
  RinexObsReader reader(kStatic2020);
  const RinexObsHeader& h = reader.header();
  EXPECT_DOUBLE_EQ(h.version, 3.02);
  EXPECT_EQ(h.obs_types.size(), 5u);
  EXPECT_EQ(h.obs_types.at('C'),
            (std::vector<std::string>{"C1I", "L1I", "D1I", "S1I", "C7I", "L7I", "D7I", "S7I"}));
  EXPECT_EQ(h.obs_types.at('E'),
            (std::vector<std::string>{"C1C", "L1C", "D1C", "S1C", "C7Q", "L7Q", "D7Q", "S7Q"}));

  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2020, 6, 3, 3, 2, 27.004)));
  EXPECT_EQ(e.time.week(), 2108);
  EXPECT_NEAR(e.time.tow_s(), 270147.004, 1e-9);
  // 21 satellites listed; G 9 has no C1C (only the L2 signal) and is omitted.
  ASSERT_EQ(e.sats.size(), 20u);
  EXPECT_EQ(find_sat(e, GnssSystem::Gps, 9), nullptr);
  std::map<GnssSystem, int> n;
  for (const auto& s : e.sats) ++n[s.sat.system];
  EXPECT_EQ(n[GnssSystem::Gps], 6);
  EXPECT_EQ(n[GnssSystem::Galileo], 3);
  EXPECT_EQ(n[GnssSystem::Beidou], 6);
  EXPECT_EQ(n[GnssSystem::Glonass], 2);
  EXPECT_EQ(n[GnssSystem::Qzss], 3);
  // Line 29: "E15  24130320.902 1 126805698.482 1      -662.797          47.000 ..."
  EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Galileo, 15}));
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 24130320.902);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 126805698.482);
  EXPECT_DOUBLE_EQ(e.sats[0].doppler_hz, -662.797);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 47.0);
  EXPECT_EQ(e.sats[0].lli, 0);
  // Line 37: "C 8  38008476.738 1 197920117.747 1 ..." (RINEX 3.02: B1I is C1I).
  const SatObservation* c8 = find_sat(e, GnssSystem::Beidou, 8);
  ASSERT_NE(c8, nullptr);
  EXPECT_DOUBLE_EQ(c8->pseudorange_m, 38008476.738);
  EXPECT_DOUBLE_EQ(c8->carrier_cycles, 197920117.747);
  EXPECT_DOUBLE_EQ(c8->cn0_dbhz, 42.0);
  // Line 41: "R12  20901667.898 4 111652957.691 1       674.963          48.000 ..."
  const SatObservation* r12 = find_sat(e, GnssSystem::Glonass, 12);
  ASSERT_NE(r12, nullptr);
  EXPECT_DOUBLE_EQ(r12->pseudorange_m, 20901667.898);
  EXPECT_DOUBLE_EQ(r12->doppler_hz, 674.963);
  EXPECT_EQ(r12->glonass_channel, 0);  // header slot list is empty
  // Line 44: "G 8  23380337.249 1 122864514.455 3     -3352.615          35.000 ..."
  const SatObservation* g8 = find_sat(e, GnssSystem::Gps, 8);
  ASSERT_NE(g8, nullptr);
  EXPECT_DOUBLE_EQ(g8->carrier_cycles, 122864514.455);
  EXPECT_DOUBLE_EQ(g8->cn0_dbhz, 35.0);

  int epochs = 1;
  std::map<GnssSystem, int> total = n;
  while (reader.next(e)) {
    ++epochs;
    for (const auto& s : e.sats) ++total[s.sat.system];
  }
  EXPECT_EQ(epochs, 986);  // grep -c '^>'
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2020, 6, 3, 3, 18, 52.005)));
  EXPECT_EQ(total[GnssSystem::Gps], 6645);
  EXPECT_EQ(total[GnssSystem::Glonass], 4735);
  EXPECT_EQ(total[GnssSystem::Galileo], 4809);
  EXPECT_EQ(total[GnssSystem::Beidou], 6790);
  EXPECT_EQ(total[GnssSystem::Qzss], 3420);
  EXPECT_EQ(reader.bytes_read(), std::filesystem::file_size(kStatic2020));
}

TEST(RinexObsReal, SystemMaskDropsOtherSystems) {
  RinexObsOptions opt;
  opt.system_mask = (1u << static_cast<int>(GnssSystem::Gps)) | (1u << static_cast<int>(GnssSystem::Glonass));
  const auto epochs = read_all(kStatic2020, opt);
  ASSERT_EQ(epochs.size(), 986u);
  const auto n = count_per_system(epochs);
  EXPECT_EQ(n.size(), 2u);
  EXPECT_EQ(n.at(GnssSystem::Gps), 6645);
  EXPECT_EQ(n.at(GnssSystem::Glonass), 4735);
  EXPECT_EQ(epochs.front().sats.size(), 8u);

  opt.system_mask = 0;
  const auto none = read_all(kStatic2020, opt);
  ASSERT_EQ(none.size(), 986u);
  EXPECT_TRUE(count_per_system(none).empty());
}

TEST(RinexObsReal, Rtklib0759Rinex210) {
  RinexObsReader reader(kRtklib0759);
  const RinexObsHeader& h = reader.header();
  EXPECT_DOUBLE_EQ(h.version, 2.10);
  EXPECT_EQ(h.file_system, 'G');
  EXPECT_EQ(h.marker_name, "0759");
  EXPECT_DOUBLE_EQ(h.approx_position_m.x(), -3976219.5082);
  EXPECT_DOUBLE_EQ(h.approx_position_m.z(), 3652512.9849);
  EXPECT_DOUBLE_EQ(h.interval_s, 30.0);
  ASSERT_EQ(h.obs_types.size(), 1u);
  EXPECT_EQ(h.obs_types.at('G'), (std::vector<std::string>{"L1", "C1", "L2", "P2"}));
  EXPECT_EQ(*h.first_obs, GpsTime::from_civil(civil(2005, 4, 2, 0, 0, 0.0)));

  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.time.week(), 1316);
  EXPECT_DOUBLE_EQ(e.time.tow_s(), 518400.0);
  ASSERT_EQ(e.sats.size(), 8u);
  // Line 19: "  55923622.160    24767686.375    43647388.2424   24767684.8224" (L1 C1 L2 P2).
  EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Gps, 3}));
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 24767686.375);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 55923622.160);
  EXPECT_EQ(e.sats[0].doppler_hz, 0.0);
  EXPECT_EQ(e.sats[0].cn0_dbhz, 0.0);
  EXPECT_EQ(e.sats[0].lli, 0);
  // Line 20: "   -691177.898    24361933.475 ..." (G 7)
  EXPECT_EQ(e.sats[1].sat, (SatId{GnssSystem::Gps, 7}));
  EXPECT_DOUBLE_EQ(e.sats[1].carrier_cycles, -691177.898);
  EXPECT_DOUBLE_EQ(e.sats[1].pseudorange_m, 24361933.475);
  EXPECT_EQ(e.sats[7].sat, (SatId{GnssSystem::Gps, 28}));

  int epochs = 1;
  int sats = 8;
  bool saw_fraction = false;
  while (reader.next(e)) {
    ++epochs;
    sats += static_cast<int>(e.sats.size());
    // Line 857: " 05  4  2  0 48  0.0040000  0  8G 1G 4G 7G11G19G20G24G28", right after an event.
    if (e.time == GpsTime::from_civil(civil(2005, 4, 2, 0, 48, 0.004))) {
      saw_fraction = true;
      ASSERT_EQ(e.sats.size(), 8u);
      EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Gps, 1}));
      EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 25881667.680);
    }
  }
  EXPECT_TRUE(saw_fraction);
  EXPECT_EQ(epochs, 120);
  EXPECT_EQ(sats, 948);
  EXPECT_EQ(reader.skipped_events(), 3u);  // three flag-4 "RINEX FILE SPLICE" comment records
  EXPECT_EQ(reader.line_number(), 1091);
}

TEST(RinexObsReal, Rtklib3040Rinex210) {
  RinexObsReader reader(kRtklib3040);
  EXPECT_EQ(reader.header().marker_name, "3040");
  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  ASSERT_EQ(e.sats.size(), 9u);
  EXPECT_EQ(e.sats[7].sat, (SatId{GnssSystem::Gps, 27}));
  // Line 19: " -41706426.668    24801780.917   -32471209.7934   24801779.3144" (G 3).
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 24801780.917);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, -41706426.668);
  int epochs = 1;
  int sats = 9;
  while (reader.next(e)) {
    ++epochs;
    sats += static_cast<int>(e.sats.size());
  }
  EXPECT_EQ(epochs, 120);
  EXPECT_EQ(sats, 1039);
  EXPECT_EQ(reader.skipped_events(), 1u);
}

// ------------------------------------------------------------------------------- synthetic files

std::string rinex2_mixed_file() {
  std::string f;
  f += hdr("     2.11           OBSERVATION DATA    M (MIXED)", "RINEX VERSION / TYPE");
  f += hdr("SYNTH", "MARKER NAME");
  f += hdr("     7    C1    P1    L1    D1    S1    P2    L2", "# / TYPES OF OBSERV");
  f += hdr("    18", "LEAP SECONDS");
  f += hdr("  2020     6     3     3     2   27.0000000     GPS", "TIME OF FIRST OBS");
  f += hdr("", "END OF HEADER");
  // Epoch 1 (line 7): 14 satellites, blank letter = GPS, clock offset in columns 69-80.
  f += " 20  6  3  3  2 27.0000000  0 14G01 02G03G04G05G06G07G08G09G10R05E11-0.000123456\n";
  f += "                                S20R06\n";
  const auto sat = [&f](double c1, double p1, double l1, char lli, double d1, double s1, double p2,
                        double l2) {
    const auto field = [](double v, char flag = ' ') { return v == 0.0 ? kNoObs : obs(v, flag, ' '); };
    f += field(c1) + field(p1) + field(l1, lli) + field(d1) + field(s1) + "\n";
    f += field(p2) + field(l2) + "\n";
  };
  sat(20000001.0, 20000001.5, 105000000.125, '1', -1234.5, 45.25, 20000002.0, 80000000.0);  // G01
  sat(20000002.0, 0, 0, ' ', 0, 0, 0, 0);               // G02 (blank letter)
  sat(0, 20000003.5, 105000003.0, ' ', 0, 38.0, 0, 0);  // G03: P1 only
  sat(0, 0, 0, ' ', 0, 0, 20000004.0, 80000004.0);      // G04: no L1 code
  for (int prn = 5; prn <= 10; ++prn) sat(20000000.0 + prn, 0, 0, ' ', 0, 0, 0, 0);
  sat(19000005.0, 0, 101000005.0, '4', 0, 0, 0, 0);  // R05
  sat(23000011.0, 0, 0, ' ', 0, 0, 0, 0);            // E11
  sat(38000020.0, 0, 0, ' ', 0, 41.0, 0, 0);         // S20
  sat(19000006.0, 0, 0, ' ', 0, 0, 0, 0);            // R06
  // Epoch 2: power failure (flag 1) with one satellite.
  f += " 20  6  3  3  2 28.0000000  1  1G01\n";
  sat(20000101.0, 0, 0, ' ', 0, 0, 0, 0);
  // Cycle-slip record (flag 6): skipped.
  f += " 20  6  3  3  2 28.0000000  6  1G01\n";
  sat(0, 0, 3.0, ' ', 0, 0, 0, 0);
  // Event flag 4: a comment and new observation types (C1 L1 S1), applied from here on.
  f += "                            4  2\n";
  f += hdr("NEW TYPES FOLLOW", "COMMENT");
  f += hdr("     3    C1    L1    S1", "# / TYPES OF OBSERV");
  f += " 20  6  3  3  2 29.0000000  0  2G01R05\n";
  f += obs(20000201.0) + obs(105000201.0, '2') + obs(44.0) + "\n";
  f += obs(19000205.0) + kNoObs + kNoObs + "\n";
  // Flag 3 (new site occupation, blank epoch) with a MARKER NAME, flag 5 (external event).
  f += "                            3  1\n";
  f += hdr("SITE2", "MARKER NAME");
  f += " 20  6  3  3  2 29.5000000  5  0\n";
  // Flag 2 (start moving antenna), no records.
  f += " 20  6  3  3  2 29.6000000  2  0\n";
  f += " 20  6  3  3  2 30.0000000  0  1 1\n";
  f += obs(20000301.0) + "\n";
  f += "\n  \n";  // trailing blank lines are tolerated at the end of the file
  return f;
}

TEST(RinexObsSynthetic, Rinex2WrappedTypesContinuationsAndEvents) {
  TempFile file(rinex2_mixed_file());
  RinexObsReader reader(file.path());
  const RinexObsHeader& h = reader.header();
  EXPECT_DOUBLE_EQ(h.version, 2.11);
  EXPECT_EQ(h.file_system, 'M');
  EXPECT_EQ(h.leap_seconds, 18);
  // RINEX 2 types listed under every system an 'M' file may hold.
  ASSERT_EQ(h.obs_types.size(), 4u);
  for (const char c : {'G', 'R', 'E', 'S'}) {
    EXPECT_EQ(h.obs_types.at(c), (std::vector<std::string>{"C1", "P1", "L1", "D1", "S1", "P2", "L2"}));
  }

  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2020, 6, 3, 3, 2, 27.0)));
  EXPECT_EQ(e.flag, 0);
  ASSERT_EQ(e.sats.size(), 13u);  // 14 listed, G04 has no C1/P1
  EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Gps, 1}));
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 20000001.0);  // C1 preferred over P1
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 105000000.125);
  EXPECT_EQ(e.sats[0].lli, 1);
  EXPECT_DOUBLE_EQ(e.sats[0].doppler_hz, -1234.5);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 45.25);
  EXPECT_EQ(e.sats[1].sat, (SatId{GnssSystem::Gps, 2}));
  EXPECT_DOUBLE_EQ(e.sats[2].pseudorange_m, 20000003.5);  // G03: P1 fallback, same L1/S1
  EXPECT_DOUBLE_EQ(e.sats[2].carrier_cycles, 105000003.0);
  EXPECT_DOUBLE_EQ(e.sats[2].cn0_dbhz, 38.0);
  EXPECT_EQ(find_sat(e, GnssSystem::Gps, 4), nullptr);
  const SatObservation* r05 = find_sat(e, GnssSystem::Glonass, 5);
  ASSERT_NE(r05, nullptr);
  EXPECT_DOUBLE_EQ(r05->pseudorange_m, 19000005.0);
  EXPECT_EQ(r05->lli, 4);
  ASSERT_NE(find_sat(e, GnssSystem::Galileo, 11), nullptr);
  const SatObservation* s20 = find_sat(e, GnssSystem::Sbas, 20);
  ASSERT_NE(s20, nullptr);
  EXPECT_DOUBLE_EQ(s20->cn0_dbhz, 41.0);
  EXPECT_EQ(e.sats.back().sat, (SatId{GnssSystem::Glonass, 6}));  // from the continuation line

  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.flag, 1);
  ASSERT_EQ(e.sats.size(), 1u);
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 20000101.0);

  ASSERT_TRUE(reader.next(e));  // after the cycle-slip record and the type change
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2020, 6, 3, 3, 2, 29.0)));
  EXPECT_EQ(reader.skipped_events(), 2u);
  EXPECT_EQ(reader.header().obs_types.at('R'), (std::vector<std::string>{"C1", "L1", "S1"}));
  ASSERT_EQ(e.sats.size(), 2u);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 105000201.0);
  EXPECT_EQ(e.sats[0].lli, 2);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 44.0);
  EXPECT_DOUBLE_EQ(e.sats[1].pseudorange_m, 19000205.0);

  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.time, GpsTime::from_civil(civil(2020, 6, 3, 3, 2, 30.0)));
  EXPECT_EQ(reader.skipped_events(), 5u);
  ASSERT_EQ(e.sats.size(), 1u);
  EXPECT_EQ(e.sats[0].sat, (SatId{GnssSystem::Gps, 1}));
  EXPECT_FALSE(reader.next(e));
  EXPECT_FALSE(reader.next(e));  // stays at end of file
}

std::string rinex3_file(const std::string& version, const std::string& time_system = "GPS") {
  std::string f;
  f += hdr("     " + version + "           OBSERVATION DATA    M", "RINEX VERSION / TYPE");
  f += hdr("SYNTH3", "MARKER NAME");
  f += hdr("G   15 C1C L1C D1C S1C C1W L1W D1W S1W C2W L2W D2W S2W C5Q", "SYS / # / OBS TYPES");
  f += hdr("       L5Q S5Q", "SYS / # / OBS TYPES");
  f += hdr("R    3 C1C L1C S1C", "SYS / # / OBS TYPES");
  f += hdr("C    6 C1X L1X C1I C2I L2I S2I", "SYS / # / OBS TYPES");
  f += hdr("I    1 C5A", "SYS / # / OBS TYPES");
  f += hdr("     1.000", "INTERVAL");
  f += hdr("  2020     6     3     3     2   27.0000000     " + time_system, "TIME OF FIRST OBS");
  f += hdr("  3 R01  1 R02 -4 R24  6", "GLONASS SLOT / FRQ #");
  f += hdr("", "END OF HEADER");
  // Line 12.
  f += "> 2020  6  3  3  2 27.0000000  0  6       0.000000123456\n";
  f += "G01" + obs(21000000.001) + obs(110000000.5, '2', '7') + obs(-100.25) + obs(40.25) + obs(21000000.9) +
       "\n";
  f += "G02" + kNoObs + kNoObs + kNoObs + kNoObs + obs(22000000.0) + obs(115000000.0, '1') + obs(55.5) +
       obs(39.0) + "\n";
  f += "C05" + obs(30000000.0) + obs(1.0) + obs(30000000.5) + obs(30000001.0) + obs(156000000.0) + obs(35.0) +
       "\n";
  f += "C06" + obs(30000006.0) + "\n";
  f += "R02" + obs(19000002.0) + obs(101000002.0) + obs(47.0) + "\n";
  f += "I05" + obs(26000005.0) + "\n";
  // Event: new GPS types (2 records), then a cycle-slip record.
  f += ">                              4  2\n";
  f += hdr("G    2 C1W L1W", "SYS / # / OBS TYPES");
  f += hdr("TYPES CHANGED", "COMMENT");
  f += "> 2020  6  3  3  2 28.0000000  6  1\n";
  f += "G01" + kNoObs + obs(1.0) + "\n";
  f += "> 2020  6  3  3  2 28.0000000  1  1\n";
  f += "G01" + obs(21000100.0) + obs(110000100.0) + "\n";
  return f;
}

TEST(RinexObsSynthetic, Rinex3PrimarySignalSelection) {
  TempFile file(rinex3_file("3.04"));
  RinexObsReader reader(file.path());
  const RinexObsHeader& h = reader.header();
  EXPECT_EQ(h.obs_types.at('G').size(), 15u);
  EXPECT_EQ(h.obs_types.at('G').back(), "S5Q");
  EXPECT_EQ(h.obs_types.at('I'), (std::vector<std::string>{"C5A"}));
  EXPECT_DOUBLE_EQ(h.interval_s, 1.0);
  EXPECT_EQ(h.glonass_slot_frequency, (std::map<int, int>{{1, 1}, {2, -4}, {24, 6}}));

  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  ASSERT_EQ(e.sats.size(), 4u);                             // C06 (B1C only in 3.04) and IRNSS dropped
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 21000000.001);  // C1C before C1W
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 110000000.5);
  EXPECT_EQ(e.sats[0].lli, 2);
  EXPECT_DOUBLE_EQ(e.sats[0].doppler_hz, -100.25);
  EXPECT_DOUBLE_EQ(e.sats[0].cn0_dbhz, 40.25);
  // G02: C1C blank, so C1W with L1W / D1W / S1W.
  EXPECT_EQ(e.sats[1].sat, (SatId{GnssSystem::Gps, 2}));
  EXPECT_DOUBLE_EQ(e.sats[1].pseudorange_m, 22000000.0);
  EXPECT_DOUBLE_EQ(e.sats[1].carrier_cycles, 115000000.0);
  EXPECT_EQ(e.sats[1].lli, 1);
  EXPECT_DOUBLE_EQ(e.sats[1].doppler_hz, 55.5);
  EXPECT_DOUBLE_EQ(e.sats[1].cn0_dbhz, 39.0);
  // C05: RINEX 3.04 B1I is C2I (C1X is B1C, C1I is not B1I).
  EXPECT_EQ(e.sats[2].sat, (SatId{GnssSystem::Beidou, 5}));
  EXPECT_DOUBLE_EQ(e.sats[2].pseudorange_m, 30000001.0);
  EXPECT_DOUBLE_EQ(e.sats[2].carrier_cycles, 156000000.0);
  EXPECT_DOUBLE_EQ(e.sats[2].cn0_dbhz, 35.0);
  EXPECT_EQ(e.sats[3].sat, (SatId{GnssSystem::Glonass, 2}));
  EXPECT_EQ(e.sats[3].glonass_channel, -4);
  EXPECT_DOUBLE_EQ(e.sats[3].cn0_dbhz, 47.0);

  ASSERT_TRUE(reader.next(e));
  EXPECT_EQ(e.flag, 1);
  EXPECT_EQ(reader.skipped_events(), 2u);
  EXPECT_EQ(reader.header().obs_types.at('G'), (std::vector<std::string>{"C1W", "L1W"}));
  ASSERT_EQ(e.sats.size(), 1u);
  EXPECT_DOUBLE_EQ(e.sats[0].pseudorange_m, 21000100.0);
  EXPECT_DOUBLE_EQ(e.sats[0].carrier_cycles, 110000100.0);
  EXPECT_FALSE(reader.next(e));
}

TEST(RinexObsSynthetic, Rinex302BeidouBand1IsB1I) {
  TempFile file(rinex3_file("3.02"));
  const auto epochs = read_all(file.path());
  ASSERT_EQ(epochs.size(), 2u);
  ASSERT_EQ(epochs[0].sats.size(), 5u);
  const SatObservation* c05 = find_sat(epochs[0], GnssSystem::Beidou, 5);
  const SatObservation* c06 = find_sat(epochs[0], GnssSystem::Beidou, 6);
  ASSERT_NE(c05, nullptr);
  ASSERT_NE(c06, nullptr);
  EXPECT_DOUBLE_EQ(c05->pseudorange_m, 30000001.0);  // C2I still first in priority
  EXPECT_DOUBLE_EQ(c06->pseudorange_m, 30000006.0);  // C1X = B1 I+Q in 3.02
}

TEST(RinexObsSynthetic, TimeSystemsConvertToGpst) {
  const GpsTime gps = GpsTime::from_civil(civil(2020, 6, 3, 3, 2, 27.0));
  {
    TempFile file(rinex3_file("3.03", "BDT"));
    RinexObsReader reader(file.path());
    EXPECT_EQ(reader.header().time_system, 'C');
    EXPECT_EQ(*reader.header().first_obs, gps + 14.0);
    ObsEpoch e;
    ASSERT_TRUE(reader.next(e));
    EXPECT_EQ(e.time, gps + 14.0);
  }
  {
    TempFile file(rinex3_file("3.03", "GLO"));
    RinexObsReader reader(file.path());
    EXPECT_EQ(reader.header().time_system, 'R');
    ObsEpoch e;
    ASSERT_TRUE(reader.next(e));
    EXPECT_EQ(e.time, gps - 3 * 3600.0 + 18.0);  // UTC(SU) + 3 h, GPS - UTC = 18 s in 2020
  }
  {
    TempFile file(rinex3_file("3.05", "GAL"));
    ObsEpoch e;
    RinexObsReader reader(file.path());
    ASSERT_TRUE(reader.next(e));
    EXPECT_EQ(e.time, gps);
  }
}

// ------------------------------------------------------------------------------- malformed input

/// RINEX 3.03: header (lines 1-27) + epoch at 28 (sats 29-36) + epoch at 37 (sats 38-45).
std::vector<std::string> v3_base() { return first_lines(kDrive2019, 45); }
/// RINEX 2.10: header (lines 1-17) + epoch at 18 (sats 19-26) + epoch at 27 (sats 28-35).
std::vector<std::string> v2_base() { return first_lines(kRtklib0759, 35); }

TEST(RinexObsMalformed, BasesAreValid) {
  EXPECT_EQ(error_line(join(v3_base())), -1);
  EXPECT_EQ(error_line(join(v2_base())), -1);
  TempFile f(join(v3_base()));
  EXPECT_EQ(read_all(f.path()).size(), 2u);
}

TEST(RinexObsMalformed, CannotOpen) {
  try {
    RinexObsReader reader("/nonexistent/dir/file.obs");
    FAIL() << "no exception";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_EQ(e.file(), "/nonexistent/dir/file.obs");
  }
}

TEST(RinexObsMalformed, TruncatedMidEpoch) {
  auto v3 = v3_base();
  v3.resize(41);  // epoch at line 37 declares 8 satellites, only 4 present
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 41);
  EXPECT_NE(msg.find("end of file"), std::string::npos) << msg;
  auto v2 = v2_base();
  v2.resize(30);
  EXPECT_EQ(error_line(join(v2)), 30);
  v2.resize(27);  // only the epoch line of the second epoch
  EXPECT_EQ(error_line(join(v2)), 27);
  // Truncated inside a line (no end-of-line): the last value may be cut, so it is rejected.
  std::string cut = join(v3_base());
  cut.resize(cut.size() - 10);
  EXPECT_EQ(error_line(cut), 45);
}

TEST(RinexObsMalformed, BadNumbers) {
  auto v3 = v3_base();
  v3[28].replace(5, 12, "21600712.0x2");  // "G 2  21600712.0x2 ..."
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 29);
  EXPECT_NE(msg.find("C1C"), std::string::npos) << msg;
  v3 = v3_base();
  v3[30].replace(40, 1, "-");  // Doppler "-964.165" -> "--964.165" (column 41)
  EXPECT_EQ(error_line(join(v3)), 31);
  v3 = v3_base();
  v3[38].replace(21, 3, "1 2");  // space inside the carrier phase of line 39
  EXPECT_EQ(error_line(join(v3)), 39);
  v3 = v3_base();
  v3[28].replace(33, 1, "x");  // LLI of L1C must be a digit or blank
  EXPECT_EQ(error_line(join(v3)), 29);
  v3 = v3_base();
  v3[10].replace(5, 1, "?");  // APPROX POSITION XYZ
  EXPECT_EQ(error_line(join(v3)), 11);
  v3 = v3_base();
  v3[27].replace(45, 9, "0.0000e-3");  // receiver clock offset field
  EXPECT_EQ(error_line(join(v3)), 28);
  auto v2 = v2_base();
  v2[20].replace(4, 1, "O");  // letter O for zero in "  17984490.035"
  EXPECT_EQ(error_line(join(v2)), 21);
  v2 = v2_base();
  v2[21] += "    1.0";  // data beyond the 4 declared types
  EXPECT_EQ(error_line(join(v2)), 22);
  v3 = v3_base();
  v3[29] += "  12345.678";  // data beyond the 4 declared types
  EXPECT_EQ(error_line(join(v3)), 30);
}

TEST(RinexObsMalformed, UnknownSystemLetter) {
  auto v3 = v3_base();
  v3[29][0] = 'X';  // "X 6 ..."
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 30);
  EXPECT_NE(msg.find("'X'"), std::string::npos) << msg;
  v3 = v3_base();
  v3[4].replace(60, 11, "MARKER NAMES");  // not a RINEX header label
  EXPECT_EQ(error_line(join(v3), &msg), 5);
  EXPECT_NE(msg.find("unknown header label"), std::string::npos) << msg;
  v3 = v3_base();
  v3[29][0] = 'R';  // a GLONASS satellite instead: declared in the header, so fine
  EXPECT_EQ(error_line(join(v3)), -1);
  v3 = v3_base();
  v3[16][0] = 'Q';  // header SYS / # / OBS TYPES
  EXPECT_EQ(error_line(join(v3)), 17);
  auto v2 = v2_base();
  v2[17][35] = 'Z';  // " 05  4  2  0  0  0.0000000  0  8G 3Z 7..."
  EXPECT_EQ(error_line(join(v2)), 18);
  v2 = v2_base();
  v2[17][35] = 'R';  // GLONASS satellite in a GPS-only RINEX 2 file
  EXPECT_EQ(error_line(join(v2)), 18);
  v2 = v2_base();
  v2[0][40] = 'X';  // satellite system of the file
  EXPECT_EQ(error_line(join(v2)), 1);
}

TEST(RinexObsMalformed, UnsupportedVersion) {
  for (const char* version : {"     1.00", "     4.00", "     3.01", "     2.00", "     3.06", "    3.03x"}) {
    auto v3 = v3_base();
    v3[0].replace(0, 9, version);
    std::string msg;
    EXPECT_EQ(error_line(join(v3), &msg), 1) << version;
    EXPECT_NE(msg.find("version"), std::string::npos) << msg;
  }
  auto v3 = v3_base();
  v3[0][20] = 'N';  // navigation file
  EXPECT_EQ(error_line(join(v3)), 1);
  v3 = v3_base();
  v3.erase(v3.begin());  // no RINEX VERSION / TYPE first
  EXPECT_EQ(error_line(join(v3)), 1);
  EXPECT_EQ(error_line(""), 1);
}

TEST(RinexObsMalformed, MissingEndOfHeader) {
  auto v3 = v3_base();
  v3.erase(v3.begin() + 26);  // the epoch line becomes line 27
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 27);
  EXPECT_NE(msg.find("END OF HEADER"), std::string::npos) << msg;
  v3 = v3_base();
  v3.resize(26);  // file ends inside the header
  EXPECT_EQ(error_line(join(v3), &msg), 26);
  EXPECT_NE(msg.find("END OF HEADER"), std::string::npos) << msg;
  auto v2 = v2_base();
  v2.erase(v2.begin() + 16);  // the epoch line (now 17) has no header label
  EXPECT_EQ(error_line(join(v2), &msg), 17);
  EXPECT_NE(msg.find("END OF HEADER"), std::string::npos) << msg;
}

TEST(RinexObsMalformed, MissingObsTypes) {
  auto v3 = v3_base();
  v3.erase(v3.begin() + 12, v3.begin() + 17);  // all five SYS / # / OBS TYPES
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 22);  // END OF HEADER
  EXPECT_NE(msg.find("SYS / # / OBS TYPES"), std::string::npos) << msg;
  v3 = v3_base();
  v3.erase(v3.begin() + 16);  // no BeiDou types: fails at the first BeiDou satellite (C11, line 34)
  EXPECT_EQ(error_line(join(v3)), 34);
  v3 = v3_base();
  v3[12].replace(3, 3, "  5");  // G declares 5 types, lists 4 on a line that holds 13
  EXPECT_EQ(error_line(join(v3)), 13);
  v3 = v3_base();
  v3[12].replace(3, 3, " 14");  // G declares 14 types: a continuation line is due
  v3[12].replace(22, 36, " C1W L1W D1W S1W C2W L2W D2W S2W C5Q");
  EXPECT_EQ(error_line(join(v3)), 14);  // the R record is not a continuation
  v3 = v3_base();
  v3[12].replace(3, 3, "  3");  // G declares 3 types, lists 4
  EXPECT_EQ(error_line(join(v3)), 13);
  auto v2 = v2_base();
  v2.erase(v2.begin() + 11);  // # / TYPES OF OBSERV
  EXPECT_EQ(error_line(join(v2), &msg), 16);
  EXPECT_NE(msg.find("TYPES OF OBSERV"), std::string::npos) << msg;
  v2 = v2_base();
  v2[11].replace(10, 2, "Q1");  // unknown RINEX 2 type
  EXPECT_EQ(error_line(join(v2)), 12);
}

TEST(RinexObsMalformed, SatelliteCountMismatch) {
  auto v3 = v3_base();
  v3[27].replace(32, 3, "  9");  // declares 9, 8 follow, then the next '>' at line 37
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 37);
  EXPECT_NE(msg.find("count mismatch"), std::string::npos) << msg;
  v3 = v3_base();
  v3[27].replace(32, 3, "  7");  // declares 7: line 36 (C28) is read where a '>' is due
  EXPECT_EQ(error_line(join(v3)), 36);
  v3 = v3_base();
  v3[27].replace(32, 3, "  x");
  EXPECT_EQ(error_line(join(v3)), 28);
  auto v2 = v2_base();
  v2[17].replace(29, 3, "  9");  // declares 9, lists 8
  EXPECT_EQ(error_line(join(v2)), 18);
  v2 = v2_base();
  v2[17].replace(29, 3, "  7");  // declares 7, lists 8
  EXPECT_EQ(error_line(join(v2)), 18);
  v2 = v2_base();
  v2.erase(v2.begin() + 25);  // one observation line missing: epoch line 26 read as data
  EXPECT_EQ(error_line(join(v2)), 26);
  v3 = v3_base();
  v3[29].replace(0, 3, "G 2");  // G 2 twice in the epoch
  EXPECT_EQ(error_line(join(v3), &msg), 30);
  EXPECT_NE(msg.find("twice"), std::string::npos) << msg;
}

TEST(RinexObsMalformed, AbsurdDates) {
  const std::vector<std::pair<std::size_t, std::string>> v3_edits = {
      {7, "13"}, {7, " 0"}, {10, "32"}, {13, "24"}, {16, "60"}, {2, "1979"}, {2, "2200"}};
  for (const auto& [col, text] : v3_edits) {
    auto v3 = v3_base();
    v3[36].replace(col, text.size(), text);  // second epoch line (37)
    EXPECT_EQ(error_line(join(v3)), 37) << text;
  }
  auto v3 = v3_base();
  v3[36].replace(18, 11, " 61.0000000");
  EXPECT_EQ(error_line(join(v3)), 37);
  v3 = v3_base();
  v3[36].replace(0, 12, "> 2019  2 30");  // February 30
  EXPECT_EQ(error_line(join(v3)), 37);
  v3 = v3_base();
  v3[17].replace(6, 6, "    14");  // TIME OF FIRST OBS month 14
  EXPECT_EQ(error_line(join(v3)), 18);
  auto v2 = v2_base();
  v2[26].replace(3, 3, " 13");
  EXPECT_EQ(error_line(join(v2)), 27);
  v2 = v2_base();
  v2[26].replace(0, 3, "   ");  // blank year
  EXPECT_EQ(error_line(join(v2)), 27);
  v2 = v2_base();
  v2[26].replace(0, 3, " 79");  // two-digit years 00-79 are 2000-2079
  EXPECT_EQ(error_line(join(v2)), -1);
}

TEST(RinexObsMalformed, UnsupportedTimeSystem) {
  auto v3 = v3_base();
  v3[17].replace(48, 3, "UTC");
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 18);
  EXPECT_NE(msg.find("time system"), std::string::npos) << msg;
}

TEST(RinexObsMalformed, MoreThan64Satellites) {
  auto v3 = v3_base();
  v3[27].replace(32, 3, " 65");
  std::string msg;
  EXPECT_EQ(error_line(join(v3), &msg), 28);
  EXPECT_NE(msg.find("64"), std::string::npos) << msg;
  auto v2 = v2_base();
  v2[17].replace(29, 3, " 65");
  EXPECT_EQ(error_line(join(v2)), 18);
}

TEST(RinexObsMalformed, BlankLinesAndEventRecords) {
  auto v3 = v3_base();
  v3.insert(v3.begin() + 36, "");  // blank line between epochs (line 37)
  EXPECT_EQ(error_line(join(v3)), 37);
  v3 = v3_base();
  v3.push_back("");
  v3.push_back("   ");
  EXPECT_EQ(error_line(join(v3)), -1);  // trailing blank lines are fine
  v3 = v3_base();
  v3.insert(v3.begin() + 36, ">                              4  2");
  v3.insert(v3.begin() + 37, std::string(60, ' ') + "COMMENT");  // only 1 of 2 records
  EXPECT_EQ(error_line(join(v3)), 39);
  v3 = v3_base();
  v3.insert(v3.begin() + 36, ">                              4  1");
  v3.insert(v3.begin() + 37, "not a header record");
  EXPECT_EQ(error_line(join(v3)), 38);
  v3 = v3_base();
  v3.insert(v3.begin() + 36, ">                              7  0");  // no flag 7
  EXPECT_EQ(error_line(join(v3)), 37);
  v3 = v3_base();
  v3.push_back(">                              4  3");
  v3.push_back(std::string(60, ' ') + "COMMENT");
  EXPECT_EQ(error_line(join(v3)), 47);  // end of file inside the event record
}

TEST(RinexObsMalformed, ReaderStaysFailed) {
  auto v3 = v3_base();
  v3[29].replace(5, 12, "21600712.0x2");
  TempFile f(join(v3));
  RinexObsReader reader(f.path());
  ObsEpoch e;
  EXPECT_THROW(reader.next(e), ParseError);
  EXPECT_THROW(reader.next(e), ParseError);
}

// ------------------------------------------------------------------------------------ robustness

/// Parses a content; true when fine, false on ParseError; anything else fails the test.
bool parses(const std::string& content) {
  TempFile f(content);
  try {
    read_all(f.path());
    return true;
  } catch (const ParseError&) {
    return false;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "unexpected exception: " << e.what();
  } catch (...) {
    ADD_FAILURE() << "unexpected non-standard exception";
  }
  return false;
}

std::string raw_prefix(const std::string& path, std::size_t lines) {
  const std::string all = slurp(path);
  std::size_t pos = 0;
  for (std::size_t i = 0; i < lines; ++i) pos = all.find('\n', pos) + 1;
  return all.substr(0, pos);
}

TEST(RinexObsRobustness, TruncationAtEveryByteOffset) {
  // CRLF RINEX 3 (3.4 KB) and LF RINEX 2 (2.6 KB): only cuts right after END OF HEADER, after the
  // first epoch or at the end parse; every other cut must be a ParseError (never a crash).
  for (const auto& [path, header_lines, epoch_lines] :
       {std::tuple{kDrive2019, 27u, 9u}, std::tuple{kRtklib0759, 17u, 9u}}) {
    const std::string full = raw_prefix(path, header_lines + 2 * epoch_lines);
    const std::size_t header_end = raw_prefix(path, header_lines).size();
    const std::size_t first_epoch_end = raw_prefix(path, header_lines + epoch_lines).size();
    ASSERT_GT(full.size(), 2000u);
    std::vector<std::size_t> ok;
    for (std::size_t n = 0; n <= full.size(); ++n) {
      if (parses(full.substr(0, n))) ok.push_back(n);
    }
    EXPECT_EQ(ok, (std::vector<std::size_t>{header_end, first_epoch_end, full.size()})) << path;
  }
}

TEST(RinexObsRobustness, ByteMutationsNeverCrash) {
  const std::string base = raw_prefix(kDrive2019, 45);
  int failures = 0;
  for (std::size_t i = 0; i < base.size(); ++i) {
    for (const char c : {'x', '9', ' ', '\0', '\n', '-', '>'}) {
      if (base[i] == c) continue;
      std::string m = base;
      m[i] = c;
      if (!parses(m)) ++failures;
    }
  }
  EXPECT_GT(failures, 0);
}

}  // namespace
}  // namespace urbantoll::gnss
