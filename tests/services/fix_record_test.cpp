// A fix travels DDS -> store row -> DDS when the server answers a re-sent epoch with what it
// stored: the round trip must keep every field the replay and the auditor read.
#include "server/fix_record.hpp"

#include <gtest/gtest.h>

namespace urbantoll::server {
namespace {

TEST(FixRecord, RoundTripKeepsEveryField) {
  dds::PositionFix f;
  f.vehicle_id("veh-0042");
  f.sequence_number(18446744073709551615ull);
  f.gps_week(2051);
  f.gps_tow_s(45874.123456789);
  f.stamp_s(45874.123456789);
  f.status(3);  // excluded
  f.mode(2);    // robust
  f.x_m(-2418235.25);
  f.y_m(5385861.5);
  f.z_m(2405025.75);
  f.lat_deg(22.30104);
  f.lon_deg(114.17923);
  f.height_m(12.5);
  f.vel_e_mps(1.25f);
  f.vel_n_mps(-3.5f);
  f.vel_u_mps(0.125f);
  f.hpl_m(17.75f);
  f.vpl_m(31.5f);
  f.satellites_used(11);
  f.satellites_in(14);
  f.excluded("G05 C11");
  f.epoch_sent_time_s(1.7e9);
  f.road_state(4);  // matched
  f.segment_id("123456789012:17");
  f.along_m(42.25);
  f.lateral_m(-1.5);
  f.road_margin(7.125);
  const store::FixRecord r = to_record(f, 1240000000123456789);
  EXPECT_EQ(r.road, "matched");
  EXPECT_EQ(r.segment, "123456789012:17");
  EXPECT_EQ(r.status, "excluded");
  EXPECT_EQ(r.mode, "robust");
  EXPECT_EQ(r.time_ns, 1240000000123456789);
  dds::PositionFix back;
  to_dds(r, back);
  EXPECT_EQ(back, f);
}

TEST(FixRecord, NoRoadsIsAnEmptyRoadState) {
  dds::PositionFix f;
  f.road_state(0);  // off
  const store::FixRecord r = to_record(f, 1);
  EXPECT_TRUE(r.road.empty());
  dds::PositionFix back;
  to_dds(r, back);
  EXPECT_EQ(back.road_state(), 0);
  f.road_state(9);  // not a state: stored as none
  EXPECT_TRUE(to_record(f, 1).road.empty());
}

TEST(FixRecord, StoreTimeIsGpsNanosecondsOrTheStamp) {
  gnss::ObsEpoch e;
  e.gps_time_valid = true;
  e.time = gnss::GpsTime::from_week_tow(2051, 45874.5);
  EXPECT_EQ(store_time_ns(e), (2051ll * 604800 + 45874) * 1000000000ll + 500000000ll);
  e.gps_time_valid = false;
  e.stamp_s = 283.25;
  EXPECT_EQ(store_time_ns(e), 283250000000ll);
}

}  // namespace
}  // namespace urbantoll::server
