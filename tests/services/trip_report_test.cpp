// The HTML trip report: what it draws (ids and classes the browser test checks too), escaping of
// hostile ids, the matched path from a road map or from the fixes.
#include "audit/trip_report.hpp"

#include <gtest/gtest.h>

#include <regex>
#include <string>

#include "audit_sample.hpp"
#include "gnss/core/constants.hpp"

namespace urbantoll {
namespace {

using test::AuditSample;

std::size_t count(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

zones::Zone sample_zone() {
  zones::Zone z;
  z.id = "ccz";
  z.name = "Congestion <charge>";
  z.polygons.push_back(
      {{{-0.0996, 51.4995}, {-0.0970, 51.4995}, {-0.0970, 51.5005}, {-0.0996, 51.5005}, {-0.0996, 51.4995}},
       {}});
  return z;
}

TEST(TripReport, DrawsFixesPathCrossingsZoneTableAndVerdict) {
  AuditSample s;
  test::fill_sample(s);
  s.reader.break_chain("car-1", 2, "prev_hash does not link");
  const auto trip = audit::explain_trip(s.reader, "car-1", s.trip_car1);
  audit::TripReportInputs in;
  in.zones = {sample_zone()};
  const std::string html = audit::render_trip_report(trip, in);
  EXPECT_EQ(count(html, "<circle class=\"fix "), trip.fixes.size());
  EXPECT_EQ(count(html, "class=\"fix ev-good\""), 15u);
  EXPECT_EQ(count(html, "class=\"fix ev-degraded\""), 10u);
  EXPECT_EQ(count(html, "<circle class=\"crossing "), 2u);
  EXPECT_EQ(count(html, "<path class=\"zone\" data-zone=\"ccz\""), 1u);
  EXPECT_NE(html.find("Congestion &lt;charge&gt;"), std::string::npos);
  // Without a road map: one polyline per charge through its matched fixes.
  EXPECT_EQ(count(html, "class=\"path-piece path-from-fixes\""), 2u);
  EXPECT_EQ(count(html, "<tr class=\"charge\">"), 2u);
  EXPECT_NE(html.find("<p id=\"chain-verdict\" class=\"broken\">BROKEN at index 2: prev_hash does not link"),
            std::string::npos);
  EXPECT_EQ(html.find("http://", html.find("<body>")), std::string::npos);  // nothing fetched
  EXPECT_EQ(html.find("https://"), std::string::npos);
}

TEST(TripReport, HostileIdsAreEscaped) {
  AuditSample s;
  const std::string hostile = "<script>alert(1)</script>\"'&";
  test::fill_sample(s, hostile);
  const auto trip = audit::explain_trip(s.reader, hostile, s.trip_car1);
  ASSERT_EQ(trip.charges.size(), 2u);
  const std::string html = audit::render_trip_report(trip, {});
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;&quot;&#39;&amp;"), std::string::npos);
  EXPECT_EQ(count(html, "<script>"), 2u);  // the report's own two
  EXPECT_EQ(audit::html_escape("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;");
}

TEST(TripReport, MatchedPathFromTheRoadMapAndRoadsNearTheTrip) {
  map::CityMap city;
  city.origin = {test::kSampleLat * gnss::kDegToRad, test::kSampleLon0 * gnss::kDegToRad, 0.0};
  city.nodes = {{1, {0.0, 0.0}}, {2, {300.0, 0.0}}, {3, {50000.0, 0.0}}, {4, {50100.0, 0.0}}};  // 3, 4 far
  map::RoadSegment near_seg, far_seg;
  near_seg.id = "w1:0";
  near_seg.from_node = 0;
  near_seg.to_node = 1;
  near_seg.length_m = 300.0;
  far_seg = near_seg;
  far_seg.id = "w2:0";
  far_seg.from_node = 2;
  far_seg.to_node = 3;
  far_seg.length_m = 100.0;
  city.segments = {near_seg, far_seg};
  city.segments_at_node = {{0}, {0}, {1}, {1}};
  const map::RoadNetwork roads(city);
  AuditSample s;
  test::fill_sample(s);
  const auto trip = audit::explain_trip(s.reader, "car-1", s.trip_car1);
  audit::TripReportInputs in;
  in.roads = &roads;
  const std::string html = audit::render_trip_report(trip, in);
  EXPECT_EQ(count(html, "<line class=\"road\" data-segment=\"w1:0\""), 1u);
  EXPECT_EQ(count(html, "data-segment=\"w2:0\""), 0u);  // 50 km away
  EXPECT_EQ(count(html, "<polyline class=\"path-piece\" data-segment=\"w1:0\""), 2u);
  // The first piece runs from 20 m to 120 m along w1:0: 100 m at the drawn scale.
  const std::regex piece(
      R"re(<polyline class="path-piece" data-segment="w1:0" points="(-?[0-9.]+),(-?[0-9.]+) (-?[0-9.]+),(-?[0-9.]+) ")re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, piece));
  const std::regex scale(R"(Scale: ([0-9.]+) m per pixel)");
  std::smatch sm;
  ASSERT_TRUE(std::regex_search(html, sm, scale));
  const double px = std::stod(m[3]) - std::stod(m[1]);
  EXPECT_NEAR(px * std::stod(sm[1]), 100.0, 1.0);
  EXPECT_NEAR(std::stod(m[2]), std::stod(m[4]), 0.11);  // east-west street
}

TEST(TripReport, OptionsAreChecked) {
  audit::TripReportOptions o;
  EXPECT_EQ(o.validate(), "");
  o.width_px = 10;
  EXPECT_NE(o.validate(), "");
  EXPECT_THROW(audit::render_trip_report({}, {}, o), std::invalid_argument);
}

}  // namespace
}  // namespace urbantoll
