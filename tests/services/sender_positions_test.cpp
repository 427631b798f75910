// Sender-supplied satellite positions: orbit bands, agreement with the broadcast ephemerides of
// the real Hong Kong 2019 navigation file, and what an unverifiable or off-ground input does to a fix.
#include "server/sender_positions.hpp"

#include <gtest/gtest.h>

#include "gnss/frames/frames.hpp"
#include "gnss/rinex/nav_reader.hpp"

namespace urbantoll::server {
namespace {

const std::string kNav = std::string(URBANTOLL_TEST_DATA) + "/urbannav-hk-tst-2019-drive/hksc1180.19n";

class SenderPositionsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    gnss::read_rinex_nav(kNav, nav_);
    epoch_.time = gnss::GpsTime::from_week_tow(2051, 45874.0);  // the drive's first epoch
    epoch_.gps_time_valid = true;
    for (const gnss::SatId sat : nav_.satellites()) {
      if (sat.system != gnss::GnssSystem::Gps || epoch_.sats.size() == 8) continue;
      const auto st = nav_.state(sat, epoch_.time + (-0.075), true);
      if (!st) continue;
      gnss::SatObservation o;
      o.sat = sat;
      o.has_sat_position = true;
      o.corrected = true;
      o.sat_position_m = st->position_m;  // at the emission time implied by no range: 75 ms
      epoch_.sats.push_back(o);
    }
    ASSERT_EQ(epoch_.sats.size(), 8u);
  }
  gnss::NavStore nav_;
  gnss::ObsEpoch epoch_;
};

TEST_F(SenderPositionsTest, BroadcastPositionsAreVerified) {
  EXPECT_EQ(check_sender_positions(epoch_, nav_, nullptr), SenderPositions::Verified);
}

TEST_F(SenderPositionsTest, ASatelliteMovedByKilometresIsImplausible) {
  epoch_.sats[3].sat_position_m += Eigen::Vector3d(0, 0, 3000.0);
  std::string why;
  EXPECT_EQ(check_sender_positions(epoch_, nav_, &why), SenderPositions::Implausible);
  EXPECT_NE(why.find("from its broadcast ephemeris"), std::string::npos) << why;
  epoch_.sats[3].sat_position_m -= Eigen::Vector3d(0, 0, 2000.0);  // 1 km off: within tolerance
  EXPECT_EQ(check_sender_positions(epoch_, nav_, nullptr), SenderPositions::Verified);
}

TEST_F(SenderPositionsTest, PositionsOffTheOrbitBandAreImplausible) {
  epoch_.sats[0].sat_position_m *= 0.5;  // 13 000 km from the geocentre
  std::string why;
  EXPECT_EQ(check_sender_positions(epoch_, nav_, &why), SenderPositions::Implausible);
  EXPECT_NE(why.find("not on an orbit"), std::string::npos) << why;
}

TEST_F(SenderPositionsTest, NoEphemerisOrNoGpsTimeIsUnverifiable) {
  gnss::NavStore empty;
  EXPECT_EQ(check_sender_positions(epoch_, empty, nullptr), SenderPositions::Unverifiable);
  epoch_.gps_time_valid = false;  // a smartLoc stamp: no absolute time to evaluate an orbit at
  EXPECT_EQ(check_sender_positions(epoch_, nav_, nullptr), SenderPositions::Unverifiable);
  for (auto& o : epoch_.sats) o.has_sat_position = false;
  EXPECT_EQ(check_sender_positions(epoch_, nav_, nullptr), SenderPositions::None);
}

gnss::Fix fix_at(double height_m, gnss::FixStatus status) {
  gnss::Fix f;
  f.status = status;
  f.geodetic = gnss::Geodetic{0.39, 1.99, height_m};
  return f;
}

TEST(SenderPositionPolicy, OffTheGroundIsFailedWhateverTheSource) {
  for (const auto check : {SenderPositions::Verified, SenderPositions::Unverifiable}) {
    gnss::Fix f = fix_at(5.0e6, gnss::FixStatus::Valid);
    EXPECT_TRUE(apply_sender_position_policy(check, true, f));
    EXPECT_EQ(f.status, gnss::FixStatus::Failed);
    f = fix_at(-1500.0, gnss::FixStatus::Valid);
    EXPECT_TRUE(apply_sender_position_policy(check, false, f));
    EXPECT_EQ(f.status, gnss::FixStatus::Failed);
  }
}

TEST(SenderPositionPolicy, UnverifiableCapsAtUncheckedUnlessTrusted) {
  gnss::Fix f = fix_at(30.0, gnss::FixStatus::Valid);
  EXPECT_TRUE(apply_sender_position_policy(SenderPositions::Unverifiable, false, f));
  EXPECT_EQ(f.status, gnss::FixStatus::Unchecked);
  f = fix_at(30.0, gnss::FixStatus::Excluded);
  EXPECT_TRUE(apply_sender_position_policy(SenderPositions::Unverifiable, false, f));
  EXPECT_EQ(f.status, gnss::FixStatus::Unchecked);
  f = fix_at(30.0, gnss::FixStatus::Valid);
  EXPECT_FALSE(apply_sender_position_policy(SenderPositions::Unverifiable, true, f));
  EXPECT_EQ(f.status, gnss::FixStatus::Valid);
  f = fix_at(30.0, gnss::FixStatus::Valid);
  EXPECT_FALSE(apply_sender_position_policy(SenderPositions::Verified, false, f));
  EXPECT_EQ(f.status, gnss::FixStatus::Valid);
  f = fix_at(30.0, gnss::FixStatus::Valid);
  EXPECT_FALSE(apply_sender_position_policy(SenderPositions::None, false, f));  // server-computed orbits
  EXPECT_EQ(f.status, gnss::FixStatus::Valid);
}

}  // namespace
}  // namespace urbantoll::server
