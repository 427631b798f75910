// The replay turns received PositionFix samples back into fixes for solve's CSV: the road match
// comes back with the segment named by a number the writer can look up.
#include "replay/fix_from_dds.hpp"

#include <gtest/gtest.h>

namespace urbantoll::replay {
namespace {

TEST(FixFromDds, RoadMatchComesBack) {
  dds::PositionFix in;
  in.status(2);
  in.road_state(static_cast<std::uint8_t>(gnss::RoadState::Matched));
  in.segment_id("4256:3");
  in.along_m(12.5);
  in.lateral_m(-1.5);
  in.road_margin(3.0);
  SegmentNumbers numbers;
  const gnss::Fix f = fix_from_dds(in, numbers.key_of(in.segment_id().to_string()));
  EXPECT_EQ(f.road.state, gnss::RoadState::Matched);
  EXPECT_EQ(numbers.name(f.road.key), "4256:3");
  EXPECT_EQ(f.road.along_m, 12.5);
  EXPECT_EQ(f.road.lateral_m, -1.5);
  EXPECT_EQ(f.road.margin, 3.0);
}

TEST(FixFromDds, UnknownRoadStateIsOff) {
  dds::PositionFix in;
  in.road_state(200);
  EXPECT_EQ(fix_from_dds(in).road.state, gnss::RoadState::Off);
}

TEST(SegmentNumbers, SameIdSameNumberUnknownNumberNoName) {
  SegmentNumbers n;
  EXPECT_EQ(n.key_of("a:0"), 0u);
  EXPECT_EQ(n.key_of("b:1"), 1u);
  EXPECT_EQ(n.key_of("a:0"), 0u);
  EXPECT_EQ(n.name(1), "b:1");
  EXPECT_TRUE(n.name(7).empty());
}

}  // namespace
}  // namespace urbantoll::replay
