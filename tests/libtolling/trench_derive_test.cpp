// Tests of trench::derive_sections on synthetic maps whose streets have known W and H: straight
// streets between rows of box buildings (a height change halfway, an open side, default heights,
// gaps, a road through a building), and the sections file written from the result.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "tolling/map/city_map.hpp"
#include "tolling/map/topology.hpp"
#include "tolling/trench/section_derive.hpp"
#include "tolling/trench/street_sections.hpp"

namespace {

using urbantoll::map::Building;
using urbantoll::map::CityMap;
using urbantoll::map::HeightSource;
using urbantoll::map::RoadSegment;
using urbantoll::trench::derive_sections;
using urbantoll::trench::DeriveOptions;
using urbantoll::trench::DeriveSummary;
using urbantoll::trench::SectionOrigin;
using urbantoll::trench::SectionSet;

constexpr double kPi = std::numbers::pi;

/// A map builder: streets along +x (east) at a given y, buildings as axis-aligned boxes.
struct MapBuilder {
  CityMap map;
  MapBuilder() { map.origin = urbantoll::gnss::Geodetic{48.87 * kPi / 180.0, 2.35 * kPi / 180.0, 50.0}; }

  RoadSegment& street(const std::string& id, double x0, double x1, double y, double width_m, int lanes,
                      bool oneway) {
    const auto from = static_cast<std::uint32_t>(map.nodes.size());
    map.nodes.push_back({0, {x0, y}});
    map.nodes.push_back({0, {x1, y}});
    RoadSegment s;
    s.id = id;
    s.from_node = from;
    s.to_node = from + 1;
    s.length_m = std::abs(x1 - x0);
    s.width_m = width_m;
    s.lanes = lanes;
    s.oneway = oneway;
    s.highway = "scene";
    map.segments.push_back(s);
    return map.segments.back();
  }

  /// A row of buildings of `frontage` m along x in [x0, x1), between y0 and y1 (counter-clockwise).
  void row(double x0, double x1, double y0, double y1, double frontage, double height,
           HeightSource source = HeightSource::TagHeight) {
    for (double x = x0; x < x1 - 1e-9; x += frontage)
      box(x, std::min(x + frontage, x1), y0, y1, height, source);
  }

  void box(double x0, double x1, double y0, double y1, double height,
           HeightSource source = HeightSource::TagHeight) {
    Building b;
    b.id = static_cast<std::int64_t>(map.buildings.size()) + 1;
    b.footprint_en_m = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
    b.height_m = height;
    b.height_source = source;
    map.buildings.push_back(b);
  }

  const CityMap& done() {
    urbantoll::map::build_segments_at_node(map);
    return map;
  }
};

// A 200 m street (east) between a left (north) row whose facade is 9 m from the centre line and a
// right (south) row at 6 m: W = 15 m. Left buildings are 20 m high up to x = 100, 32 m after;
// right ones 15 m. Two-way, 7 m carriageway.
TEST(TrenchDerive, HeightChangeHalfwayGivesTwoSections) {
  MapBuilder m;
  m.street("main:0", 0.0, 200.0, 0.0, 7.0, 2, false);
  m.row(-20.0, 100.0, 9.0, 21.0, 20.0, 20.0);
  m.row(100.0, 220.0, 9.0, 21.0, 20.0, 32.0);
  m.row(-20.0, 220.0, -18.0, -6.0, 24.0, 15.0);
  DeriveSummary sum;
  const SectionSet set = derive_sections(m.done(), {}, &sum);
  SCOPED_TRACE(sum.to_string());
  ASSERT_EQ(set.sections.size(), 2u);
  EXPECT_EQ(sum.segments, 1);
  EXPECT_EQ(sum.segments_split, 1);
  EXPECT_EQ(sum.profiles, 40);  // every 5 m
  EXPECT_EQ(sum.sections_height_guessed, 0);
  const auto& a = set.sections[0];
  const auto& b = set.sections[1];
  EXPECT_EQ(a.segment, "main:0");
  EXPECT_EQ(a.origin, SectionOrigin::Derived);
  EXPECT_DOUBLE_EQ(a.antenna_height_m, 1.5);
  // The cut lies between the profiles at 97.5 and 102.5 m.
  EXPECT_NEAR(a.line_en_m.front().x(), 0.0, 1e-9);
  EXPECT_NEAR(a.line_en_m.back().x(), 100.0, 1e-9);
  EXPECT_NEAR(b.line_en_m.front().x(), 100.0, 1e-9);
  EXPECT_NEAR(b.line_en_m.back().x(), 200.0, 1e-9);
  for (const auto* s : {&a, &b}) {
    EXPECT_NEAR(s->model.width_m, 15.0, 0.5);
    EXPECT_NEAR(s->model.height_right_m, 15.0 - 1.5, 0.5);
    EXPECT_NEAR(s->model.azimuth_rad, kPi / 2.0, 1e-9);  // east
    EXPECT_FALSE(s->model.height_guessed);
    // Right-hand traffic, two-way: the lanes' middle is 7/4 m right of the centre line.
    EXPECT_NEAR(s->model.lateral_p, (9.0 + 1.75) / 15.0, 1e-6);
    EXPECT_NEAR(s->model.lateral_min_p, (9.0 - 3.5) / 15.0, 1e-6);
    EXPECT_NEAR(s->model.lateral_max_p, (9.0 + 3.5) / 15.0, 1e-6);
    EXPECT_NEAR(s->model.width_sigma_m, 0.0, 1e-9);  // regular rows: no spread
  }
  EXPECT_NEAR(a.model.height_left_m, 20.0 - 1.5, 0.5);
  EXPECT_NEAR(b.model.height_left_m, 32.0 - 1.5, 0.5);
  EXPECT_EQ(a.model.index, 0u);
  EXPECT_EQ(b.model.index, 1u);
  EXPECT_NEAR(sum.width_median_m, 15.0, 0.5);

  // Left-hand traffic mirrors the lane offset; a one-way street drives in the middle.
  DeriveOptions left;
  left.driving_side = urbantoll::trench::DrivingSide::Left;
  EXPECT_NEAR(derive_sections(m.map, left).sections[0].model.lateral_p, (9.0 - 1.75) / 15.0, 1e-6);
  m.map.segments[0].oneway = true;
  EXPECT_NEAR(derive_sections(m.map).sections[0].model.lateral_p, 9.0 / 15.0, 1e-6);
}

// Buildings on the right only: the left side is open (H = 0), W = reach + right distance, and
// P still puts the vehicle at its true distance from the right facade.
TEST(TrenchDerive, OpenSide) {
  MapBuilder m;
  m.street("open:0", 0.0, 100.0, 0.0, 6.0, 2, false);
  m.row(-10.0, 110.0, -17.0, -5.0, 15.0, 12.0);
  DeriveSummary sum;
  const SectionSet set = derive_sections(m.done(), {}, &sum);
  SCOPED_TRACE(sum.to_string());
  ASSERT_EQ(set.sections.size(), 1u);
  const auto& s = set.sections[0].model;
  EXPECT_EQ(sum.sections_open_left, 1);
  EXPECT_EQ(sum.sections_open_right, 0);
  EXPECT_EQ(sum.profiles_open_left, 20);
  EXPECT_DOUBLE_EQ(s.height_left_m, 0.0);
  EXPECT_NEAR(s.height_right_m, 10.5, 0.5);
  EXPECT_NEAR(s.width_m, 40.0 + 5.0, 0.5);
  EXPECT_NEAR((1.0 - s.lateral_p) * s.width_m, 5.0 - 1.5, 1e-6);  // vehicle to right facade
  // No building at all: no section (both sides open) unless asked for.
  MapBuilder empty;
  empty.street("field:0", 0.0, 100.0, 0.0, 6.0, 2, false);
  DeriveSummary es;
  EXPECT_TRUE(derive_sections(empty.done(), {}, &es).sections.empty());
  EXPECT_EQ(es.sections_open_skipped, 1);
  EXPECT_EQ(es.segments_without_section, 1);
  DeriveOptions keep;
  keep.keep_open_sections = true;
  const SectionSet open = derive_sections(empty.map, keep);
  ASSERT_EQ(open.sections.size(), 1u);
  EXPECT_DOUBLE_EQ(open.sections[0].model.height_left_m + open.sections[0].model.height_right_m, 0.0);
}

// One right-hand building rests on the city default height: the section says so and its H_sigma
// is at least the guessed-height sigma. A 12 m side street (a gap in the left row) and one odd
// building change nothing: medians.
TEST(TrenchDerive, GuessedHeightGapsAndOutliers) {
  MapBuilder m;
  m.street("guess:0", 0.0, 120.0, 0.0, 7.0, 2, false);
  m.row(-10.0, 50.0, 8.0, 20.0, 20.0, 18.0);
  m.row(62.0, 130.0, 8.0, 20.0, 17.0, 18.0);  // gap 50..62: a side street
  m.row(-10.0, 130.0, -19.0, -7.0, 20.0, 21.0);
  m.map.buildings.back().height_source = HeightSource::CityDefault;  // the last right one, x 110..130
  m.box(30.0, 40.0, -7.0, -6.0, 60.0);  // a tower 1 m in front of the right facade
  DeriveSummary sum;
  const SectionSet set = derive_sections(m.done(), {}, &sum);
  SCOPED_TRACE(sum.to_string());
  ASSERT_EQ(set.sections.size(), 1u);
  const auto& s = set.sections[0].model;
  EXPECT_NEAR(s.width_m, 15.0, 0.5);
  EXPECT_NEAR(s.height_left_m, 16.5, 0.5);
  EXPECT_NEAR(s.height_right_m, 19.5, 0.5);
  EXPECT_TRUE(s.height_guessed);
  EXPECT_GE(s.height_sigma_m, 5.0);
  EXPECT_EQ(sum.sections_height_guessed, 1);
  EXPECT_GT(sum.profiles_open_left, 0);
}

// A width change (the right row steps back by 8 m after x = 60) splits too; a road through a
// footprint gives no usable profile there; a segment of 0.5 m is skipped.
TEST(TrenchDerive, WidthChangeInsideBuildingAndShortSegment) {
  MapBuilder m;
  m.street("w:0", 0.0, 120.0, 0.0, 7.0, 2, false);
  m.row(-10.0, 130.0, 6.0, 18.0, 20.0, 15.0);
  m.row(-10.0, 60.0, -18.0, -6.0, 14.0, 15.0);
  m.row(60.0, 130.0, -26.0, -14.0, 14.0, 15.0);
  m.street("through:0", 0.0, 30.0, 500.0, 6.0, 2, false);
  m.box(-5.0, 35.0, 490.0, 510.0, 20.0);  // the road runs inside this footprint
  m.street("stub:0", 0.0, 0.5, 900.0, 6.0, 2, false);
  DeriveSummary sum;
  const SectionSet set = derive_sections(m.done(), {}, &sum);
  SCOPED_TRACE(sum.to_string());
  ASSERT_EQ(set.sections.size(), 2u);
  EXPECT_NEAR(set.sections[0].model.width_m, 12.0, 0.5);
  EXPECT_NEAR(set.sections[1].model.width_m, 20.0, 0.5);
  EXPECT_NEAR(set.sections[0].line_en_m.back().x(), 60.0, 2.5 + 1e-9);
  EXPECT_EQ(sum.profiles_inside_building, 6);
  EXPECT_EQ(sum.segments_skipped_short, 1);
  EXPECT_EQ(sum.segments_without_section, 1);
  EXPECT_EQ(sum.segments, 3);
}

TEST(TrenchDerive, OptionsAreValidated) {
  EXPECT_EQ(DeriveOptions{}.validate(), "");
  DeriveOptions o;
  o.profile_spacing_m = 0.0;
  EXPECT_NE(o.validate().find("spacing"), std::string::npos);
  o = {};
  o.antenna_height_m = -1.0;
  EXPECT_NE(o.validate().find("antenna"), std::string::npos);
  o = {};
  o.default_lateral_p = 1.5;
  EXPECT_FALSE(o.validate().empty());
  CityMap empty;
  EXPECT_THROW((void)derive_sections(empty, o), std::invalid_argument);
}

// What derive makes is a valid sections file: written and read back, the numbers and the
// height_guessed flag stay.
TEST(TrenchDerive, SectionsFileRoundTrip) {
  MapBuilder m;
  m.street("rt:0", 0.0, 80.0, 0.0, 7.0, 2, false);
  m.row(-10.0, 90.0, 8.0, 20.0, 20.0, 18.0, HeightSource::CityDefault);
  m.row(-10.0, 90.0, -19.0, -7.0, 20.0, 21.0);
  const SectionSet set = derive_sections(m.done());
  ASSERT_EQ(set.sections.size(), 1u);
  const std::string text = urbantoll::trench::sections_to_geojson(set);
  const SectionSet back = urbantoll::trench::parse_sections_geojson(text, &set.origin);
  ASSERT_EQ(back.sections.size(), 1u);
  const auto& x = set.sections[0];
  const auto& y = back.sections[0];
  EXPECT_EQ(y.segment, "rt:0");
  EXPECT_EQ(y.origin, SectionOrigin::Derived);
  EXPECT_TRUE(y.model.height_guessed);
  EXPECT_NEAR(y.model.width_m, x.model.width_m, 1e-6);
  EXPECT_NEAR(y.model.height_left_m, x.model.height_left_m, 1e-6);
  EXPECT_NEAR(y.model.height_right_m, x.model.height_right_m, 1e-6);
  EXPECT_NEAR(y.model.lateral_p, x.model.lateral_p, 1e-6);
  EXPECT_NEAR((y.line_en_m.back() - x.line_en_m.back()).norm(), 0.0, 1e-3);
}

}  // namespace
