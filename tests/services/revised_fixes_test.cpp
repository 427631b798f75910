// Fixes held for the decoder's lag (solve and serve share it): released oldest first once `lag`
// newer ones came, each revision applied to the held fix of its time, the rest on flush.
#include "common/revised_fixes.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace urbantoll::service {
namespace {

constexpr int kWeek = 2100;

gnss::Fix fix_at(double tow_s, std::uint32_t key) {
  gnss::Fix f;
  f.status = gnss::FixStatus::Valid;
  f.gps_time_valid = true;
  f.time = gnss::GpsTime::from_week_tow(kWeek, tow_s);
  f.position_m = Eigen::Vector3d(3.98e6, -1.0e4, 4.97e6);
  f.road.state = gnss::RoadState::Matched;
  f.road.key = key;
  return f;
}

/// A revision of the epoch at `tow_s` to segment `key`.
gnss::RoadRevision revision(double tow_s, std::uint32_t key) {
  gnss::RoadRevision r;
  r.valid = true;
  r.time_s = kWeek * 604800.0 + tow_s;
  r.key = key;
  r.along_m = 5.5;
  return r;
}

struct Released {
  std::vector<int> tags;
  std::vector<std::uint32_t> keys;
  void operator()(const gnss::Fix& f, const int& tag) {
    tags.push_back(tag);
    keys.push_back(f.road.key);
  }
};

TEST(RevisedFixes, HoldsLagFixesAndAppliesEachRevisionToItsEpoch) {
  RevisedFixes<int> held(2);
  Released out;
  held.push(fix_at(100, 1), 0, std::ref(out));
  gnss::Fix f1 = fix_at(101, 1);
  f1.road_revision = revision(100, 7);  // the epoch before was on segment 7 after all
  held.push(f1, 1, std::ref(out));
  EXPECT_TRUE(out.tags.empty());
  EXPECT_EQ(held.size(), 2u);
  held.push(fix_at(102, 1), 2, std::ref(out));
  ASSERT_EQ(out.tags, std::vector<int>{0});
  EXPECT_EQ(out.keys, std::vector<std::uint32_t>{7});
  held.flush(std::ref(out));
  EXPECT_EQ(out.tags, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(out.keys, (std::vector<std::uint32_t>{7, 1, 1}));
  EXPECT_TRUE(held.empty());
}

TEST(RevisedFixes, ARevisionOfAReleasedEpochChangesNothing) {
  RevisedFixes<int> held(1);
  Released out;
  held.push(fix_at(100, 1), 0, std::ref(out));
  held.push(fix_at(101, 1), 1, std::ref(out));
  gnss::Fix f2 = fix_at(102, 1);
  f2.road_revision = revision(100, 9);  // beyond the lag: already released
  held.push(f2, 2, std::ref(out));
  held.flush(std::ref(out));
  EXPECT_EQ(out.keys, (std::vector<std::uint32_t>{1, 1, 1}));
}

TEST(RevisedFixes, LagZeroReleasesAtOnce) {
  RevisedFixes<int> held(0);
  Released out;
  held.push(fix_at(100, 3), 5, std::ref(out));
  EXPECT_EQ(out.tags, std::vector<int>{5});
  EXPECT_TRUE(held.empty());
}

TEST(RevisedFixes, OnlyTheDecoderWithRoadsHoldsFixes) {
  gnss::PipelineOptions o;
  o.map_aided.selection = gnss::RoadSelectionRule::Decoder;
  o.map_aided.decoder.lag_epochs = 4;
  EXPECT_EQ(road_lag_epochs(o, true), 4u);
  EXPECT_EQ(road_lag_epochs(o, false), 0u);
  o.map_aided.selection = gnss::RoadSelectionRule::Residual;
  EXPECT_EQ(road_lag_epochs(o, true), 0u);
}

}  // namespace
}  // namespace urbantoll::service
