// service::from_dds(GnssEpoch): what the server lets in from the network. A valid epoch converts
// back field by field (to_dds round trip); each malformed field is refused with its reason.
#include "common/dds_convert.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <string>

#include "service_test_support.hpp"

namespace urbantoll::service {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

dds::SatObs sat_obs(std::uint8_t system, std::uint8_t prn) {
  dds::SatObs s;
  s.system(system);
  s.prn(prn);
  s.pseudorange_m(2.2e7 + prn * 1000.0);
  s.carrier_cycles(1.15e8);
  s.doppler_hz(-1234.5);
  s.cn0_dbhz(45.0f);
  return s;
}

/// A well-formed epoch: GPS week 2051, four GPS satellites.
dds::GnssEpoch valid_epoch() {
  dds::GnssEpoch s;
  s.vehicle_id("veh-0001");
  s.sequence_number(7);
  s.gps_week(2051);
  s.gps_tow_s(45874.5);
  s.stamp_s(45874.5);
  for (std::uint8_t prn = 1; prn <= 4; ++prn) s.sats().push_back(sat_obs(0, prn));
  return s;
}

EpochRejection convert(const dds::GnssEpoch& s) {
  gnss::ObsEpoch out;
  return from_dds(s, out);
}

TEST(DdsConvert, HandBuiltEpochIsAccepted) { EXPECT_EQ(convert(valid_epoch()), EpochRejection::None); }

TEST(DdsConvert, DriveEpochRoundTripsFieldByField) {
  for (std::size_t i = 0; i < 5; ++i) {
    const gnss::ObsEpoch& in = test::drive_epochs().at(i);
    ASSERT_GE(in.sats.size(), 4u);
    dds::GnssEpoch s;
    to_dds("veh-0001", 100 + i, in, 1.5e9, s);
    EXPECT_EQ(s.vehicle_id().to_string(), "veh-0001");
    EXPECT_EQ(s.sequence_number(), 100 + i);
    EXPECT_EQ(s.sent_time_s(), 1.5e9);
    gnss::ObsEpoch out;
    ASSERT_EQ(from_dds(s, out), EpochRejection::None);
    EXPECT_TRUE(out.gps_time_valid);
    EXPECT_NEAR(out.time - in.time, 0.0, 1e-9);
    EXPECT_EQ(out.time.week(), in.time.week());
    EXPECT_NEAR(out.stamp_s, in.time.tow_s(), 1e-9);
    ASSERT_EQ(out.sats.size(), in.sats.size());
    for (std::size_t k = 0; k < in.sats.size(); ++k) {
      const gnss::SatObservation &a = in.sats[k], &b = out.sats[k];
      EXPECT_EQ(b.sat, a.sat);
      EXPECT_EQ(b.pseudorange_m, a.pseudorange_m);
      EXPECT_EQ(b.carrier_cycles, a.carrier_cycles);
      EXPECT_EQ(b.doppler_hz, a.doppler_hz);
      EXPECT_NEAR(b.cn0_dbhz, a.cn0_dbhz, 1e-4);  // travels as a float
      EXPECT_EQ(b.lli, a.lli);
      EXPECT_EQ(b.glonass_channel, a.glonass_channel);
      EXPECT_FALSE(b.has_sat_position);
    }
  }
}

TEST(DdsConvert, TimeOfWeekIsRoundedToTheNanosecond) {
  gnss::ObsEpoch in;
  in.time = gnss::GpsTime::from_week_tow(2051, 45874.0) + 0.123456789;
  in.gps_time_valid = true;
  in.sats.push_back(gnss::SatObservation{});
  in.sats[0].sat = gnss::SatId{gnss::GnssSystem::Gps, 5};
  in.sats[0].pseudorange_m = 2.1e7;
  dds::GnssEpoch s;
  to_dds("veh", 1, in, 0.0, s);
  gnss::ObsEpoch out;
  ASSERT_EQ(from_dds(s, out), EpochRejection::None);
  EXPECT_EQ(out.time.whole_seconds(), in.time.whole_seconds());
  EXPECT_NEAR(out.time.fraction_s(), 0.123456789, 1e-15);  // not the double tow's 7e-12 s ulp error
}

TEST(DdsConvert, SenderPositionsRoundTrip) {
  gnss::ObsEpoch in;
  in.time = gnss::GpsTime::from_week_tow(2051, 45874.0);
  gnss::SatObservation o;
  o.sat = gnss::SatId{gnss::GnssSystem::Beidou, 14};
  o.pseudorange_m = 2.3e7;
  o.has_sat_position = true;
  o.corrected = true;
  o.sat_position_m = Eigen::Vector3d(-1.2e7, 2.1e7, 1.1e7);
  o.range_variance_m2 = 4.0;
  in.sats.push_back(o);
  dds::GnssEpoch s;
  to_dds("veh", 1, in, 0.0, s);
  gnss::ObsEpoch out;
  ASSERT_EQ(from_dds(s, out), EpochRejection::None);
  ASSERT_EQ(out.sats.size(), 1u);
  EXPECT_TRUE(out.sats[0].has_sat_position);
  EXPECT_TRUE(out.sats[0].corrected);
  EXPECT_EQ(out.sats[0].sat_position_m, o.sat_position_m);
  EXPECT_EQ(out.sats[0].range_variance_m2, 4.0);
}

TEST(DdsConvert, StampOnlyEpochKeepsItsStamp) {
  gnss::ObsEpoch in;
  in.gps_time_valid = false;
  in.stamp_s = 1234.25;
  dds::GnssEpoch s;
  to_dds("veh", 1, in, 0.0, s);
  EXPECT_EQ(s.gps_week(), -1);
  gnss::ObsEpoch out;
  ASSERT_EQ(from_dds(s, out), EpochRejection::None);
  EXPECT_FALSE(out.gps_time_valid);
  EXPECT_EQ(out.stamp_s, 1234.25);
}

TEST(DdsConvert, VehicleIds) {
  EXPECT_TRUE(valid_vehicle_id("a"));
  EXPECT_TRUE(valid_vehicle_id("Veh_01.hk:tst-9"));
  EXPECT_TRUE(valid_vehicle_id(std::string(32, 'x')));
  EXPECT_FALSE(valid_vehicle_id(""));
  EXPECT_FALSE(valid_vehicle_id(std::string(33, 'x')));
  EXPECT_FALSE(valid_vehicle_id("veh 1"));
  EXPECT_FALSE(valid_vehicle_id("veh\n1"));
  EXPECT_FALSE(valid_vehicle_id("veh!"));
  EXPECT_FALSE(valid_vehicle_id("veh/1"));
  EXPECT_FALSE(valid_vehicle_id(std::string("ve\0h", 4)));
}

TEST(DdsConvert, BadVehicleIdsAreRefused) {
  for (const std::string id : {"", "veh 1", "veh\n1", "veh!", "\x1b[31m"}) {
    dds::GnssEpoch s = valid_epoch();
    s.vehicle_id(id);
    EXPECT_EQ(convert(s), EpochRejection::BadVehicleId) << '"' << id << '"';
  }
  // string<32>: the DDS type itself cannot carry 33 characters (it truncates on assignment), so a
  // 33-character id can only be refused by valid_vehicle_id (above); 32 are accepted.
  dds::GnssEpoch s = valid_epoch();
  s.vehicle_id(std::string(32, 'v'));
  EXPECT_EQ(convert(s), EpochRejection::None);
}

TEST(DdsConvert, NaNTimesAreBadTime) {
  dds::GnssEpoch s = valid_epoch();
  s.gps_tow_s(kNaN);
  EXPECT_EQ(convert(s), EpochRejection::BadTime);
  s = valid_epoch();
  s.stamp_s(kNaN);
  EXPECT_EQ(convert(s), EpochRejection::BadTime);
  s = valid_epoch();
  s.gps_tow_s(std::numeric_limits<double>::infinity());
  EXPECT_EQ(convert(s), EpochRejection::BadTime);
}

TEST(DdsConvert, GpsWeekOutOfRangeIsBadTime) {
  for (int week : {0, kMinGpsWeek - 1, 10001}) {
    dds::GnssEpoch s = valid_epoch();
    s.gps_week(week);
    EXPECT_EQ(convert(s), EpochRejection::BadTime) << week;
  }
  for (int week : {kMinGpsWeek, 10000}) {
    dds::GnssEpoch s = valid_epoch();
    s.gps_week(week);
    EXPECT_EQ(convert(s), EpochRejection::None) << week;
  }
}

TEST(DdsConvert, TimeOfWeekOutOfRangeIsBadTime) {
  for (double tow : {-1.0, -1e-9, 604800.0, 1e7}) {
    dds::GnssEpoch s = valid_epoch();
    s.gps_tow_s(tow);
    EXPECT_EQ(convert(s), EpochRejection::BadTime) << tow;
  }
  for (double tow : {0.0, 604799.999}) {
    dds::GnssEpoch s = valid_epoch();
    s.gps_tow_s(tow);
    EXPECT_EQ(convert(s), EpochRejection::None) << tow;
  }
}

TEST(DdsConvert, NegativeStampWithoutGpsWeekIsBadTime) {
  dds::GnssEpoch s = valid_epoch();
  s.gps_week(-1);
  s.gps_tow_s(-1.0);
  s.stamp_s(-1.0);
  EXPECT_EQ(convert(s), EpochRejection::BadTime);
  s.gps_tow_s(12.5);
  s.stamp_s(12.5);
  EXPECT_EQ(convert(s), EpochRejection::None);
}

TEST(DdsConvert, BadSatellitesAreRefused) {
  auto with_sat = [](std::uint8_t system, std::uint8_t prn) {
    dds::GnssEpoch s = valid_epoch();
    s.sats().push_back(sat_obs(system, prn));
    return convert(s);
  };
  EXPECT_EQ(with_sat(gnss::kSystemCount, 5), EpochRejection::BadSatellite);  // unknown system
  EXPECT_EQ(with_sat(255, 5), EpochRejection::BadSatellite);
  EXPECT_EQ(with_sat(0, 0), EpochRejection::BadSatellite);
  EXPECT_EQ(with_sat(0, 65), EpochRejection::BadSatellite);
  EXPECT_EQ(with_sat(0, 3), EpochRejection::BadSatellite);  // G03 twice
  EXPECT_EQ(with_sat(3, 3), EpochRejection::None);          // C03 is another satellite
  EXPECT_EQ(with_sat(0, 64), EpochRejection::None);
}

TEST(DdsConvert, MoreThanMaxSatellitesIsBadSatellite) {
  dds::GnssEpoch s = valid_epoch();
  s.sats().clear();
  for (std::uint8_t prn = 1; prn <= 32; ++prn) {
    s.sats().push_back(sat_obs(0, prn));
    s.sats().push_back(sat_obs(2, prn));
  }
  ASSERT_EQ(s.sats().size(), gnss::kMaxSatsPerEpoch);
  EXPECT_EQ(convert(s), EpochRejection::None);
  s.sats().push_back(sat_obs(3, 1));
  EXPECT_EQ(convert(s), EpochRejection::BadSatellite);
}

TEST(DdsConvert, AbsurdObservationsAreBadRange) {
  auto with = [](auto change) {
    dds::GnssEpoch s = valid_epoch();
    change(s.sats()[2]);
    return convert(s);
  };
  EXPECT_EQ(with([](dds::SatObs& o) { o.pseudorange_m(kNaN); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.pseudorange_m(-1.0); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.pseudorange_m(1e9); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.carrier_cycles(kNaN); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.doppler_hz(kNaN); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.doppler_hz(2e5); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.cn0_dbhz(150.0f); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.cn0_dbhz(-1.0f); }), EpochRejection::BadRange);
  EXPECT_EQ(with([](dds::SatObs& o) { o.pseudorange_m(0.0); }), EpochRejection::None);  // absent
}

TEST(DdsConvert, SenderPositionOffAnyOrbitIsBadRange) {
  auto with_position = [](double x, double y, double z) {
    dds::GnssEpoch s = valid_epoch();
    s.sats()[0].has_sat_position(true);
    s.sats()[0].sat_x_m(x);
    s.sats()[0].sat_y_m(y);
    s.sats()[0].sat_z_m(z);
    return convert(s);
  };
  EXPECT_EQ(with_position(1e6, 0, 0), EpochRejection::BadRange);
  EXPECT_EQ(with_position(0, 0, 2e8), EpochRejection::BadRange);
  EXPECT_EQ(with_position(kNaN, 2.6e7, 0), EpochRejection::BadRange);
  EXPECT_EQ(with_position(0, 2.656e7, 0), EpochRejection::None);
}

TEST(DdsConvert, EveryRejectionHasItsOwnName) {
  std::set<std::string> names;
  for (int r = 0; r < kEpochRejectionCount; ++r) {
    const std::string name = to_string(static_cast<EpochRejection>(r));
    EXPECT_NE(name, "?") << r;
    EXPECT_FALSE(name.empty()) << r;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(kEpochRejectionCount));
  EXPECT_EQ(to_string(EpochRejection::None), std::string("none"));
  // kEpochRejectionCount is one past the last reason: no name beyond it.
  EXPECT_STREQ(to_string(static_cast<EpochRejection>(kEpochRejectionCount)), "?");
}

}  // namespace
}  // namespace urbantoll::service

namespace urbantoll::service {
namespace {

gnss::Fix matched_fix() {
  gnss::Fix f;
  f.status = gnss::FixStatus::Valid;
  f.road.state = gnss::RoadState::Matched;
  f.road.key = 3;
  f.road.along_m = 12.5;
  f.road.lateral_m = 1.75;
  f.road.margin = 4.0;
  return f;
}

TEST(DdsConvert, FixCarriesItsRoadMatch) {
  dds::PositionFix out;
  to_dds("veh-1", 7, matched_fix(), 0.0, out, "4256:3");
  EXPECT_EQ(out.road_state(), static_cast<std::uint8_t>(gnss::RoadState::Matched));
  EXPECT_EQ(out.segment_id().to_string(), "4256:3");
  EXPECT_EQ(out.along_m(), 12.5);
  EXPECT_EQ(out.lateral_m(), 1.75);
  EXPECT_EQ(out.road_margin(), 4.0);
}

TEST(DdsConvert, UnmatchedFixHasNoSegmentAndLongIdsAreCut) {
  gnss::Fix f = matched_fix();
  f.road.state = gnss::RoadState::NoCandidate;
  dds::PositionFix out;
  to_dds("veh-1", 7, f, 0.0, out, "4256:3");
  EXPECT_EQ(out.road_state(), static_cast<std::uint8_t>(gnss::RoadState::NoCandidate));
  EXPECT_TRUE(out.segment_id().to_string().empty());
  EXPECT_EQ(out.along_m(), 0.0);
  to_dds("veh-1", 7, matched_fix(), 0.0, out, std::string(60, '9') + ":1");
  EXPECT_EQ(out.segment_id().to_string(), std::string(48, '9'));
}

}  // namespace
}  // namespace urbantoll::service
