// Tests of the section index: a straight canyon, an L-shaped pair of sections, positions out of
// reach, the lateral sign, the along offset, the nearest of two parallel sections, ECEF input, the
// options, and concurrent calls.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <thread>
#include <vector>

#include "tolling/trench/section_index.hpp"

namespace {

using urbantoll::gnss::Geodetic;
using urbantoll::trench::SectionIndex;
using urbantoll::trench::SectionRecord;
using urbantoll::trench::SectionSet;
using V2 = Eigen::Vector2d;

constexpr double kDeg = std::numbers::pi / 180.0;
const Geodetic kOrigin{48.8566 * kDeg, 2.3522 * kDeg, 80.0};

SectionRecord section(const std::string& segment, std::vector<V2> line, double width_m) {
  SectionRecord r;
  r.segment = segment;
  r.line_en_m = std::move(line);
  r.model.width_m = width_m;
  r.model.height_left_m = r.model.height_right_m = 20.0;
  return r;
}

// A 200 m canyon along the east axis (W = 20 m) cut into four 50 m sections of two segments.
SectionSet canyon() {
  SectionSet s;
  s.origin = kOrigin;
  for (int k = 0; k < 4; ++k) {
    s.sections.push_back(section("canyon:" + std::to_string(k / 2),
                                 {{-100.0 + 50.0 * k, 0.0}, {-50.0 + 50.0 * k, 0.0}}, 20.0));
  }
  return s;
}

TEST(TrenchSectionIndex, StraightCanyon) {
  const SectionIndex index(canyon());
  EXPECT_EQ(index.size(), 4u);
  const auto m = index.section_at_en({-30.0, 2.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
  EXPECT_EQ(&index.record(1).model, m.section);
  EXPECT_NEAR(m.along_m, 20.0, 1e-12);    // along offset from the section's own start (-50 m)
  EXPECT_NEAR(m.lateral_m, -2.0, 1e-12);  // north of an eastward street: left
  EXPECT_NEAR(m.distance_m, 2.0, 1e-12);
  // Every point of the canyon gets the section it lies in.
  for (double e = -99.5; e < 100.0; e += 1.0) {
    const auto k = index.section_at_en({e, -7.0});
    ASSERT_NE(k.section, nullptr) << e;
    EXPECT_EQ(k.section->index, static_cast<std::uint32_t>((e + 100.0) / 50.0)) << e;
    EXPECT_NEAR(k.lateral_m, 7.0, 1e-12);
  }
  const auto span = index.sections_for_segment("canyon:1");
  ASSERT_EQ(span.size(), 2u);
  EXPECT_EQ(span[0], 2u);
  EXPECT_EQ(span[1], 3u);
  EXPECT_TRUE(index.sections_for_segment("canyon:9").empty());
  EXPECT_THROW((void)index.record(4), std::out_of_range);
}

TEST(TrenchSectionIndex, LateralSignIsRightOfFromTo) {
  SectionSet s;
  s.origin = kOrigin;
  s.sections.push_back(section("north", {{0.0, 0.0}, {0.0, 100.0}}, 12.0));   // driving north
  s.sections.push_back(section("west", {{300.0, 0.0}, {200.0, 0.0}}, 12.0));  // driving west
  const SectionIndex index(s);
  const auto east_of_north = index.section_at_en({3.0, 50.0});
  ASSERT_NE(east_of_north.section, nullptr);
  EXPECT_NEAR(east_of_north.lateral_m, 3.0, 1e-12);  // east of a northward street: right
  EXPECT_NEAR(index.section_at_en({-4.0, 50.0}).lateral_m, -4.0, 1e-12);
  const auto north_of_west = index.section_at_en({250.0, 5.0});
  ASSERT_NE(north_of_west.section, nullptr);
  EXPECT_EQ(north_of_west.section->index, 1u);
  EXPECT_NEAR(north_of_west.lateral_m, 5.0, 1e-12);  // north of a westward street: right
  EXPECT_NEAR(north_of_west.along_m, 50.0, 1e-12);
}

TEST(TrenchSectionIndex, LShapedPair) {
  // One section east from (0, 0) to (100, 0), the next north from (100, 0) to (100, 100).
  SectionSet s;
  s.origin = kOrigin;
  s.sections.push_back(section("a", {{0.0, 0.0}, {100.0, 0.0}}, 16.0));
  s.sections.push_back(section("b", {{100.0, 0.0}, {100.0, 100.0}}, 16.0));
  const SectionIndex index(s);
  auto m = index.section_at_en({50.0, 3.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 0u);
  m = index.section_at_en({97.0, 60.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
  EXPECT_NEAR(m.lateral_m, -3.0, 1e-12);
  EXPECT_NEAR(m.along_m, 60.0, 1e-12);
  // Inside the corner: nearer to the first section's line, inside both extents.
  m = index.section_at_en({96.0, 2.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 0u);
  m = index.section_at_en({98.0, 5.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
  // Outside the corner (south-east of it): past the end of "a", before the start of "b"; nearer
  // to b's extended line: both are clamped, the nearest (equal distance here) is the lower index.
  m = index.section_at_en({103.0, -3.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 0u);
  EXPECT_NEAR(m.along_m, 103.0, 1e-12);  // beyond the end: along the extended line
  EXPECT_NEAR(m.distance_m, std::hypot(3.0, 3.0), 1e-12);
  // Just inside b's extent (north of its start), south-east of a's end: b wins as not clamped.
  m = index.section_at_en({104.0, 0.5});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
  EXPECT_NEAR(m.lateral_m, 4.0, 1e-12);
}

TEST(TrenchSectionIndex, BendInOneSection) {
  // One polyline section with a right-angle bend: along runs on through the bend.
  SectionSet s;
  s.origin = kOrigin;
  s.sections.push_back(section("bend", {{0.0, 0.0}, {100.0, 0.0}, {100.0, 100.0}}, 16.0));
  const SectionIndex index(s);
  auto m = index.section_at_en({100.0 - 2.0, 30.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_NEAR(m.along_m, 130.0, 1e-12);
  EXPECT_NEAR(m.lateral_m, -2.0, 1e-12);
  m = index.section_at_en({103.0, -4.0});  // outside the bend, nearest to the vertex
  ASSERT_NE(m.section, nullptr);
  EXPECT_NEAR(m.along_m, 100.0, 1e-12);
  EXPECT_NEAR(m.distance_m, 5.0, 1e-12);
  EXPECT_NEAR(m.lateral_m, 5.0, 1e-12);  // right of the eastward piece
}

TEST(TrenchSectionIndex, FarPositionGetsNoSection) {
  const SectionIndex index(canyon());
  EXPECT_EQ(index.section_at_en({0.0, 15.01}).section, nullptr);  // W/2 + 5 m = 15 m
  EXPECT_NE(index.section_at_en({0.0, 14.99}).section, nullptr);
  EXPECT_EQ(index.section_at_en({5000.0, 0.0}).section, nullptr);
  EXPECT_EQ(index.section_at_en({-115.01, 0.0}).section, nullptr);  // past the first end, out of reach
  const auto clamped = index.section_at_en({-110.0, 1.0});          // past the end but in reach
  ASSERT_NE(clamped.section, nullptr);
  EXPECT_EQ(clamped.section->index, 0u);
  EXPECT_NEAR(clamped.along_m, -10.0, 1e-12);
  EXPECT_NEAR(clamped.lateral_m, -1.0, 1e-12);
  EXPECT_EQ(index.section_at_en({std::nan(""), 0.0}).section, nullptr);

  SectionIndex::Options wide;
  wide.max_distance_m = 40.0;
  const SectionIndex far(canyon(), wide);
  EXPECT_NE(far.section_at_en({0.0, 39.0}).section, nullptr);
  EXPECT_EQ(far.section_at_en({0.0, 41.0}).section, nullptr);
  EXPECT_EQ(SectionIndex(SectionSet{}).section_at_en({0.0, 0.0}).section, nullptr);
}

TEST(TrenchSectionIndex, NearestOfTwoParallelSections) {
  // Two parallel one-way carriageways 12 m apart (each W = 30 m, so both reach every point).
  SectionSet s;
  s.origin = kOrigin;
  s.sections.push_back(section("east", {{0.0, 0.0}, {100.0, 0.0}}, 30.0));
  s.sections.push_back(section("west", {{100.0, 12.0}, {0.0, 12.0}}, 30.0));
  const SectionIndex index(s);
  auto m = index.section_at_en({40.0, 5.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 0u);
  EXPECT_NEAR(m.lateral_m, -5.0, 1e-12);
  m = index.section_at_en({40.0, 7.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
  EXPECT_NEAR(m.lateral_m, -5.0, 1e-12);
  EXPECT_NEAR(m.along_m, 60.0, 1e-12);
  m = index.section_at_en({40.0, 6.0});  // half way: the lower index
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 0u);
  // Inside the extent beats nearer but clamped: past the end of "east" at 2 m, inside "west" at 10 m.
  s.sections[1].line_en_m = {{200.0, 12.0}, {0.0, 12.0}};
  const SectionIndex longer(s);
  m = longer.section_at_en({102.0, 2.0});
  ASSERT_NE(m.section, nullptr);
  EXPECT_EQ(m.section->index, 1u);
}

TEST(TrenchSectionIndex, EcefPositionsAndManySections) {
  // A grid of 21 x 21 streets every 100 m (sections between junctions), asked through ECEF.
  SectionSet s;
  s.origin = kOrigin;
  for (int j = -10; j <= 10; ++j) {
    for (int i = -10; i < 10; ++i) {
      s.sections.push_back(section("h", {{100.0 * i, 100.0 * j}, {100.0 * (i + 1), 100.0 * j}}, 14.0));
      s.sections.push_back(section("v", {{100.0 * j, 100.0 * i}, {100.0 * j, 100.0 * (i + 1)}}, 14.0));
    }
  }
  const SectionIndex index(s);
  const Eigen::Vector3d o = urbantoll::gnss::geodetic_to_ecef(kOrigin);
  const Eigen::Matrix3d r = urbantoll::gnss::ecef_to_enu_rotation(kOrigin.lat_rad, kOrigin.lon_rad);
  for (int k = 0; k < 200; ++k) {
    // Along the street at n = 300, about 4 m north of it, at least 15 m from every cross street.
    const V2 en(-1000.0 + 100.0 * (k / 10) + 15.0 + 7.0 * (k % 10), 300.0 + 4.0 - 0.02 * k);
    const Eigen::Vector3d ecef = o + r.transpose() * Eigen::Vector3d(en.x(), en.y(), 1.5);
    const auto m = index.section_at(ecef);
    ASSERT_NE(m.section, nullptr) << k;
    const auto& rec = index.record(m.section->index);
    EXPECT_EQ(rec.segment, "h") << k;
    EXPECT_NEAR(rec.line_en_m[0].y(), 300.0, 1e-9) << k;
    EXPECT_NEAR(rec.line_en_m[0].x(), 100.0 * std::floor(en.x() / 100.0), 1e-9) << k;
    EXPECT_NEAR(m.lateral_m, -(4.0 - 0.02 * k), 1e-6) << k;
    EXPECT_NEAR(m.along_m, en.x() - rec.line_en_m[0].x(), 1e-6) << k;
  }
}

TEST(TrenchSectionIndex, ConcurrentConstCalls) {
  const SectionIndex index(canyon());
  std::vector<std::thread> threads;
  std::vector<int> bad(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 20000; ++k) {
        const double e = -99.5 + static_cast<double>((k * 7 + t) % 199);
        const auto m = index.section_at_en({e, 1.0});
        if (m.section == nullptr || m.section->index != static_cast<std::uint32_t>((e + 100.0) / 50.0))
          ++bad[t];
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int t = 0; t < 4; ++t) EXPECT_EQ(bad[t], 0);
}

TEST(TrenchSectionIndex, RefusesBadOptionsAndSections) {
  SectionIndex::Options o;
  EXPECT_TRUE(o.validate().empty());
  o.margin_m = -1.0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW(SectionIndex(canyon(), o), std::invalid_argument);
  o = {};
  o.max_distance_m = std::nan("");
  EXPECT_THROW(SectionIndex(canyon(), o), std::invalid_argument);

  SectionSet s = canyon();
  s.sections[2].line_en_m = {{1.0, 1.0}};
  EXPECT_THROW(SectionIndex{s}, std::invalid_argument);
  s = canyon();
  s.sections[1].line_en_m = {{1.0, 1.0}, {1.0, 1.0}};
  EXPECT_THROW(SectionIndex{s}, std::invalid_argument);
  s = canyon();
  s.sections[0].model.width_m = 0.0;
  EXPECT_THROW(SectionIndex{s}, std::invalid_argument);
  // Indices follow the position in the set whatever the records said.
  s = canyon();
  s.sections[3].model.index = 77;
  EXPECT_EQ(SectionIndex(s).record(3).model.index, 3u);
}

}  // namespace
