// smartLoc reader: the Berlin Potsdamer Platz file against a plain text scan done here (epoch,
// satellite and odometry counts, first-epoch values), and malformed inputs written to temporary
// files (each must raise ParseError at the right line).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/core/error.hpp"
#include "gnss/smartloc/smartloc_reader.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

const std::string kBerlin =
    std::string(URBANTOLL_TEST_DATA) + "/smartloc-berlin-potsdamer-platz/Berlin_Potsdamer_Platz_Input.txt";

struct TextRecord {
  std::string type;
  std::vector<std::string> fields;
};

std::vector<TextRecord> scan(const std::string& path) {
  std::ifstream in(path);
  std::vector<TextRecord> out;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    TextRecord r;
    ss >> r.type;
    std::string f;
    while (ss >> f) r.fields.push_back(f);
    if (!r.type.empty()) out.push_back(r);
  }
  return out;
}

double num(const std::string& s) { return std::strtod(s.c_str(), nullptr); }

TEST(SmartLoc, BerlinCountsMatchTextScan) {
  const auto recs = scan(kBerlin);
  std::size_t pr_lines = 0, odom_lines = 0, epochs = 0;
  std::string last_stamp;
  for (const auto& r : recs) {
    if (r.type == "pseudorange3") {
      ++pr_lines;
      if (epochs == 0 || r.fields[0] != last_stamp) ++epochs;
      last_stamp = r.fields[0];
    } else if (r.type == "odom3") {
      ++odom_lines;
    }
  }
  EXPECT_EQ(epochs, 1372u);
  EXPECT_EQ(pr_lines, 20038u);
  EXPECT_EQ(odom_lines, 1372u);

  SmartLocReader reader(kBerlin);
  ObsEpoch e;
  std::size_t n = 0, sats = 0;
  double previous = -1.0;
  while (reader.next(e)) {
    ++n;
    sats += e.sats.size();
    EXPECT_FALSE(e.gps_time_valid);
    EXPECT_GT(e.stamp_s, previous);
    previous = e.stamp_s;
    ASSERT_FALSE(e.sats.empty());
  }
  EXPECT_EQ(n, epochs);
  EXPECT_EQ(sats, pr_lines);
  EXPECT_EQ(reader.odometry_count(), odom_lines);
  EXPECT_FALSE(reader.next(e));  // stays at the end
}

TEST(SmartLoc, BerlinFirstEpochValues) {
  const auto recs = scan(kBerlin);
  std::vector<TextRecord> first;
  for (const auto& r : recs) {
    if (r.type != "pseudorange3") continue;
    if (!first.empty() && r.fields[0] != first.front().fields[0]) break;
    first.push_back(r);
  }
  ASSERT_FALSE(first.empty());
  SmartLocReader reader(kBerlin);
  ObsEpoch e;
  ASSERT_TRUE(reader.next(e));
  ASSERT_EQ(e.sats.size(), first.size());
  EXPECT_EQ(e.stamp_s, num(first[0].fields[0]));
  for (std::size_t i = 0; i < first.size(); ++i) {
    const auto& f = first[i].fields;  // stamp, pr, var, x, y, z, id, system, elevation, cn0
    const SatObservation& s = e.sats[i];
    const int code = static_cast<int>(num(f[7]));
    const int id = static_cast<int>(num(f[6]));
    if (code == 1) {
      EXPECT_EQ(s.sat.system, GnssSystem::Gps);
      EXPECT_EQ(s.sat.prn, id);
    } else {
      ASSERT_EQ(code, 4);  // this file has GPS and GLONASS (ids 3xx = slot + 300)
      EXPECT_EQ(s.sat.system, GnssSystem::Glonass);
      EXPECT_EQ(s.sat.prn, id - 300);
    }
    EXPECT_EQ(s.pseudorange_m, num(f[1]));
    EXPECT_EQ(s.range_variance_m2, num(f[2]));
    EXPECT_EQ(s.sat_position_m.x(), num(f[3]));
    EXPECT_EQ(s.sat_position_m.y(), num(f[4]));
    EXPECT_EQ(s.sat_position_m.z(), num(f[5]));
    EXPECT_NEAR(s.elevation_hint_rad, num(f[8]) * kPi / 180.0, 1e-15);
    EXPECT_EQ(s.cn0_dbhz, num(f[9]));
    EXPECT_TRUE(s.has_sat_position);
    EXPECT_TRUE(s.corrected);
  }
  // The literal first line of the file: G12, 19949087.65382 m, C/N0 49.
  EXPECT_EQ(e.sats[0].sat.to_string(), "G12");
  EXPECT_EQ(e.sats[0].pseudorange_m, 19949087.65382);
  EXPECT_EQ(e.sats[0].cn0_dbhz, 49.0);
  EXPECT_EQ(e.sats[1].sat.to_string(), "R20");
  EXPECT_EQ(e.stamp_s, 0.0);
}

// --- synthetic files ---------------------------------------------------------------------------

using test::TempFile;

std::string pr(const std::string& stamp, int id, int sys, const std::string& range = "21000000.5") {
  return "pseudorange3 " + stamp + " " + range + " 25 14567933.9 2809850.9 21875628.0 " + std::to_string(id) +
         " " + std::to_string(sys) + " 45.5 42   \n";
}
const std::string kOdom = "odom3 0.1 6.5 0 0 0 0 -0.0066 0.0025 0.0009 0.0009 4e-06 4e-06 4e-06\n";

// Reads to the end; returns the line of the ParseError (or -1 when none was thrown).
long error_line(const std::string& content, std::string* message = nullptr) {
  TempFile t(content);
  SmartLocReader r(t.str());
  ObsEpoch e;
  try {
    while (r.next(e)) {
    }
  } catch (const ParseError& err) {
    if (message) *message = err.what();
    EXPECT_EQ(err.file(), t.str());
    return err.line();
  }
  return -1;
}

TEST(SmartLoc, WellFormedSyntheticFile) {
  const std::string content = kOdom + pr("1", 5, 1) + pr("1", 305, 4) + "\n" + kOdom + pr("1.5", 5, 1) +
                              pr("1.5", 7, 32) + pr("1.5", 3, 8) + pr("1.5", 2, 16) + kOdom +
                              "odom3 2.25 7.25 0 0 0 0 0.125 0 0 0 0 0 0\n";
  TempFile t(content);
  SmartLocReader r(t.str());
  ObsEpoch e;
  ASSERT_TRUE(r.next(e));
  EXPECT_EQ(e.stamp_s, 1.0);
  ASSERT_EQ(e.sats.size(), 2u);
  EXPECT_EQ(e.sats[1].sat.to_string(), "R05");
  ASSERT_TRUE(r.next(e));
  EXPECT_EQ(e.stamp_s, 1.5);
  ASSERT_EQ(e.sats.size(), 4u);
  EXPECT_EQ(e.sats[1].sat.system, GnssSystem::Beidou);
  EXPECT_EQ(e.sats[2].sat.system, GnssSystem::Galileo);
  EXPECT_FALSE(r.next(e));
  EXPECT_EQ(r.odometry_count(), 4u);
  EXPECT_EQ(r.last_odometry().stamp_s, 2.25);
  EXPECT_EQ(r.last_odometry().speed_mps, 7.25);
  EXPECT_EQ(r.last_odometry().yaw_rate_radps, 0.125);
}

TEST(SmartLoc, BadNumber) {
  std::string msg;
  EXPECT_EQ(error_line(kOdom + pr("0", 5, 1) + pr("0", 6, 1, "2100x000.5") + pr("0", 7, 1), &msg), 3);
  EXPECT_NE(msg.find(":3:"), std::string::npos) << msg;
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("nan", 6, 1)), 2);
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("1", 6, 1, "")), 2);  // empty range -> 10 fields
}

TEST(SmartLoc, TenFields) {
  const std::string ten = "pseudorange3 0 21000000.5 25 14567933.9 2809850.9 21875628.0 5 1 45.5\n";
  EXPECT_EQ(error_line(pr("0", 4, 1) + kOdom + ten), 3);
}

TEST(SmartLoc, UnknownSystemCode) {
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("0", 6, 3)), 2);
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("0", 6, 64)), 2);
  EXPECT_EQ(error_line(kOdom + pr("0", 6, 0)), 2);
}

TEST(SmartLoc, NonIntegerOrOutOfRangeSatelliteId) {
  // The satellite id is an integer like the system code; "5.5" is malformed, not satellite 5.
  const std::string frac = "pseudorange3 0 21000000.5 25 14567933.9 2809850.9 21875628.0 5.5 1 45.5 42\n";
  EXPECT_EQ(error_line(pr("0", 4, 1) + frac), 2);
  EXPECT_EQ(error_line(pr("0", 4, 1) + pr("0", 0, 1)), 2);
  EXPECT_EQ(error_line(pr("0", 4, 1) + pr("0", 65, 1)), 2);
}

TEST(SmartLoc, TimeGoingBackwards) {
  // The backwards stamp at line 5 starts (and is rejected as) a new epoch.
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("1", 5, 1) + pr("1", 6, 1) + kOdom + pr("0.5", 5, 1)), 5);
  // Also when the earlier stamp reappears after a later epoch.
  EXPECT_EQ(error_line(pr("2", 5, 1) + pr("3", 5, 1) + pr("2", 5, 1)), 3);
}

TEST(SmartLoc, DuplicateSatelliteInEpoch) {
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("0", 6, 1) + pr("0", 5, 4) + pr("0", 5, 1)), 4);
  // The same satellite in consecutive epochs is fine.
  EXPECT_EQ(error_line(pr("0", 5, 1) + pr("1", 5, 1)), -1);
}

TEST(SmartLoc, UnknownRecordAndMissingFile) {
  EXPECT_EQ(error_line(pr("0", 5, 1) + "gibberish 1 2 3\n"), 2);
  EXPECT_EQ(error_line(pr("0", 5, 1) + "odom3 0.1 x\n"), 2);
  EXPECT_THROW(SmartLocReader("/nonexistent/dir/file.txt"), ParseError);
}

}  // namespace
}  // namespace urbantoll::gnss
