// Tests of the street sections GeoJSON file (docs/urban-trench.md): reading every property with its
// default, degrees at the edge and radians inside, the write -> read round trip, and refusals that
// name the file, the feature and the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <stdexcept>
#include <string>

#include "tolling/map/local_frame.hpp"
#include "tolling/trench/street_sections.hpp"

namespace {

using urbantoll::gnss::Geodetic;
using urbantoll::trench::parse_sections_geojson;
using urbantoll::trench::SectionOrigin;
using urbantoll::trench::SectionSet;

constexpr double kDeg = std::numbers::pi / 180.0;
const Geodetic kOrigin{48.0 * kDeg, 2.0 * kDeg, 50.0};

std::string collection(const std::string& features) {
  return R"({"type": "FeatureCollection", "features": [)" + features + "]}";
}

std::string feature(const std::string& properties,
                    const std::string& coordinates = "[[2.0, 48.0], [2.0, 48.001]]",
                    const std::string& type = "LineString") {
  return R"({"type": "Feature", "geometry": {"type": ")" + type + R"(", "coordinates": )" + coordinates +
         R"(}, "properties": {)" + properties + "}}";
}

// The message of the runtime_error that parsing `text` throws ("" when it does not throw).
std::string error_of(const std::string& text) {
  try {
    (void)parse_sections_geojson(text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return {};
}

TEST(TrenchSections, OriginNames) {
  for (const SectionOrigin o :
       {SectionOrigin::Truth, SectionOrigin::Derived, SectionOrigin::Learned, SectionOrigin::Manual}) {
    EXPECT_EQ(urbantoll::trench::section_origin_from_string(urbantoll::trench::to_string(o)), o);
  }
  EXPECT_STREQ(urbantoll::trench::to_string(SectionOrigin::Truth), "truth");
  EXPECT_THROW((void)urbantoll::trench::section_origin_from_string("Truth"), std::invalid_argument);
}

TEST(TrenchSections, ReadsPropertiesAndDefaults) {
  const std::string text = collection(
      feature(R"("segment": "12:0", "W": 20, "H": 18.5)") + "," +
      feature(R"("segment": "12:1", "W": 14.5, "H": 3, "H_left": 10, "H_right": 0, "P": 0.7, "P_min": 0.2,
                 "P_max": 0.8, "azimuth_deg": 450, "W_sigma": 1, "H_sigma": 2, "P_sigma": 0.05,
                 "azimuth_sigma_deg": 3, "height_guessed": true, "origin": "learned",
                 "antenna_height_m": 1.2, "passes": 7, "colour": "red")",
              "[[2.0, 48.001], [2.001, 48.001], [2.002, 48.001]]") +
      "," +
      feature(R"("segment": "12:2", "W": 8, "H_left": 4, "H_right": 6, "origin": "truth")",
              "[[2.002, 48.001], [2.002, 48.0]]"));
  urbantoll::trench::SectionReadReport report;
  const SectionSet set = parse_sections_geojson(text, &kOrigin, &report);
  EXPECT_EQ(report.features, 3);
  EXPECT_EQ(report.sections, 3);
  EXPECT_EQ(report.guessed_height, 1);
  ASSERT_EQ(set.sections.size(), 3u);
  EXPECT_DOUBLE_EQ(set.origin.lat_rad, kOrigin.lat_rad);
  EXPECT_DOUBLE_EQ(set.origin.height_m, 50.0);

  const auto& a = set.sections[0];
  EXPECT_EQ(a.segment, "12:0");
  EXPECT_EQ(a.model.index, 0u);
  EXPECT_DOUBLE_EQ(a.model.width_m, 20.0);
  EXPECT_DOUBLE_EQ(a.model.height_left_m, 18.5);
  EXPECT_DOUBLE_EQ(a.model.height_right_m, 18.5);
  EXPECT_DOUBLE_EQ(a.model.lateral_p, 0.5);
  EXPECT_DOUBLE_EQ(a.model.lateral_min_p, 0.0);
  EXPECT_DOUBLE_EQ(a.model.lateral_max_p, 1.0);
  EXPECT_NEAR(a.model.azimuth_rad, 0.0, 1e-9);  // due north, from the line
  EXPECT_EQ(a.model.width_sigma_m, 0.0);
  EXPECT_FALSE(a.model.height_guessed);
  EXPECT_EQ(a.origin, SectionOrigin::Manual);
  EXPECT_DOUBLE_EQ(a.antenna_height_m, 1.5);
  EXPECT_EQ(a.passes, 0);
  ASSERT_EQ(a.line_en_m.size(), 2u);
  EXPECT_NEAR(a.line_en_m[0].norm(), 0.0, 1e-6);  // the origin's point
  EXPECT_NEAR(a.line_en_m[1].y(), 111.2, 0.1);    // 0.001 degree of latitude

  const auto& b = set.sections[1];
  EXPECT_EQ(b.model.index, 1u);
  EXPECT_DOUBLE_EQ(b.model.height_left_m, 10.0);  // per side overrides H
  EXPECT_DOUBLE_EQ(b.model.height_right_m, 0.0);
  EXPECT_DOUBLE_EQ(b.model.lateral_p, 0.7);
  EXPECT_DOUBLE_EQ(b.model.lateral_min_p, 0.2);
  EXPECT_DOUBLE_EQ(b.model.lateral_max_p, 0.8);
  EXPECT_NEAR(b.model.azimuth_rad, 90.0 * kDeg, 1e-12);  // given, wrapped into [0, 360)
  EXPECT_DOUBLE_EQ(b.model.width_sigma_m, 1.0);
  EXPECT_DOUBLE_EQ(b.model.height_sigma_m, 2.0);
  EXPECT_DOUBLE_EQ(b.model.lateral_sigma_p, 0.05);
  EXPECT_NEAR(b.model.azimuth_sigma_rad, 3.0 * kDeg, 1e-15);
  EXPECT_TRUE(b.model.height_guessed);
  EXPECT_EQ(b.origin, SectionOrigin::Learned);
  EXPECT_DOUBLE_EQ(b.antenna_height_m, 1.2);
  EXPECT_EQ(b.passes, 7);
  EXPECT_EQ(b.line_en_m.size(), 3u);

  const auto& c = set.sections[2];
  EXPECT_DOUBLE_EQ(c.model.height_left_m, 4.0);  // no H: both sides given
  EXPECT_DOUBLE_EQ(c.model.height_right_m, 6.0);
  // Southwards, from the line in the local frame (meridian convergence 150 m east: 2.6e-5 rad).
  EXPECT_NEAR(c.model.azimuth_rad, 180.0 * kDeg, 5e-5);
  EXPECT_EQ(c.origin, SectionOrigin::Truth);
}

TEST(TrenchSections, DefaultOriginIsTheFirstCoordinateAtZeroHeight) {
  const SectionSet set = parse_sections_geojson(
      collection(feature(R"("segment": "s", "W": 10, "H": 5)", "[[2.5, 47.5], [2.501, 47.5]]")));
  EXPECT_NEAR(set.origin.lat_rad, 47.5 * kDeg, 1e-15);
  EXPECT_NEAR(set.origin.lon_rad, 2.5 * kDeg, 1e-15);
  EXPECT_EQ(set.origin.height_m, 0.0);
  EXPECT_NEAR(set.sections[0].line_en_m[0].norm(), 0.0, 1e-9);
  EXPECT_NEAR(set.sections[0].model.azimuth_rad, 90.0 * kDeg, 1e-5);  // east
  EXPECT_TRUE(parse_sections_geojson(collection("")).sections.empty());
}

TEST(TrenchSections, WriteThenReadGivesTheSameNumbers) {
  SectionSet set;
  set.origin = kOrigin;
  for (int i = 0; i < 3; ++i) {
    urbantoll::trench::SectionRecord r;
    r.segment = "canyon:" + std::to_string(i);
    r.line_en_m = {{-200.0 + 50.0 * i, 3.25}, {-150.0 + 50.0 * i, 3.25 + 0.1 * i}};
    if (i == 2) r.line_en_m.push_back({-80.0, 20.0});
    r.model.width_m = 20.0 + 0.123456789 * i;
    r.model.height_left_m = 28.5;
    r.model.height_right_m = 12.25 * i;
    r.model.lateral_p = 0.675;
    r.model.lateral_min_p = 0.15;
    r.model.lateral_max_p = 0.85;
    r.model.azimuth_rad = 1.5 + 0.01 * i;
    r.model.width_sigma_m = 0.1 * i;
    r.model.height_sigma_m = 1.75;
    r.model.lateral_sigma_p = 0.01;
    r.model.azimuth_sigma_rad = 0.02;
    r.model.height_guessed = i == 1;
    r.model.index = static_cast<std::uint32_t>(i);
    r.origin = i == 0 ? SectionOrigin::Truth : SectionOrigin::Derived;
    r.antenna_height_m = 1.5;
    r.passes = i;
    set.sections.push_back(r);
  }
  const auto path = (std::filesystem::temp_directory_path() / "urbantoll_trench_sections.geojson").string();
  urbantoll::trench::write_sections_geojson(set, path);
  const SectionSet back = urbantoll::trench::read_sections_geojson(path, &set.origin);
  std::filesystem::remove(path);
  ASSERT_EQ(back.sections.size(), set.sections.size());
  for (std::size_t i = 0; i < set.sections.size(); ++i) {
    SCOPED_TRACE(i);
    const auto& a = set.sections[i];
    const auto& b = back.sections[i];
    EXPECT_EQ(a.segment, b.segment);
    ASSERT_EQ(a.line_en_m.size(), b.line_en_m.size());
    for (std::size_t k = 0; k < a.line_en_m.size(); ++k)
      EXPECT_LT((a.line_en_m[k] - b.line_en_m[k]).norm(), 1e-6);
    EXPECT_NEAR(a.model.width_m, b.model.width_m, 1e-6);
    EXPECT_NEAR(a.model.height_left_m, b.model.height_left_m, 1e-6);
    EXPECT_NEAR(a.model.height_right_m, b.model.height_right_m, 1e-6);
    EXPECT_NEAR(a.model.lateral_p, b.model.lateral_p, 1e-6);
    EXPECT_NEAR(a.model.lateral_min_p, b.model.lateral_min_p, 1e-6);
    EXPECT_NEAR(a.model.lateral_max_p, b.model.lateral_max_p, 1e-6);
    EXPECT_NEAR(a.model.azimuth_rad, b.model.azimuth_rad, 1e-6);
    EXPECT_NEAR(a.model.width_sigma_m, b.model.width_sigma_m, 1e-6);
    EXPECT_NEAR(a.model.height_sigma_m, b.model.height_sigma_m, 1e-6);
    EXPECT_NEAR(a.model.lateral_sigma_p, b.model.lateral_sigma_p, 1e-6);
    EXPECT_NEAR(a.model.azimuth_sigma_rad, b.model.azimuth_sigma_rad, 1e-6);
    EXPECT_EQ(a.model.height_guessed, b.model.height_guessed);
    EXPECT_EQ(a.model.index, b.model.index);
    EXPECT_EQ(a.origin, b.origin);
    EXPECT_NEAR(a.antenna_height_m, b.antenna_height_m, 1e-6);
    EXPECT_EQ(a.passes, b.passes);
  }
  // The text itself: WGS-84 degrees, the origin as in roads.geojson.
  const auto j = nlohmann::json::parse(urbantoll::trench::sections_to_geojson(set));
  EXPECT_EQ(j["type"], "FeatureCollection");
  EXPECT_NEAR(j["urbantoll_origin"]["lat_deg"].get<double>(), 48.0, 1e-12);
  EXPECT_NEAR(j["features"][0]["properties"]["azimuth_deg"].get<double>(), 1.5 / kDeg, 1e-9);
  EXPECT_EQ(j["features"][0]["properties"]["origin"], "truth");
}

TEST(TrenchSections, WriterRefusesALineOfOnePoint) {
  SectionSet set;
  set.origin = kOrigin;
  set.sections.resize(1);
  set.sections[0].segment = "x";
  set.sections[0].line_en_m = {{0.0, 0.0}};
  EXPECT_THROW((void)urbantoll::trench::sections_to_geojson(set), std::invalid_argument);
}

TEST(TrenchSections, BadInputNamesTheFeatureAndTheReason) {
  const std::string good = feature(R"("segment": "a", "W": 10, "H": 5)");
  struct Case {
    std::string text, expected;
  };
  const Case cases[] = {
      {"{\"type\": \"FeatureCollection\", \"features\": [", "not valid JSON"},
      {"[1, 2]", "top level is not a JSON object"},
      {R"({"type": "Feature"})", "not a FeatureCollection"},
      {R"({"type": "FeatureCollection"})", "without a 'features' array"},
      {collection(good + "," + feature(R"("segment": "b", "H": 5)")), "feature 2: missing 'W'"},
      {collection(feature(R"("segment": "b", "W": "wide", "H": 5)")), "feature 1: 'W' is not a number"},
      {collection(feature(R"("segment": "b", "W": 0, "H": 5)")), "feature 1: 'W' must be > 0"},
      {collection(feature(R"("segment": "b", "W": 10)")), "feature 1: missing 'H'"},
      {collection(feature(R"("segment": "b", "W": 10, "H_left": 3)")), "feature 1: missing 'H'"},
      {collection(good + "," + good + "," + feature(R"("segment": "b", "W": 10, "H": -2)")),
       "feature 3: 'H' must be >= 0 (got -2)"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 2, "H_right": -1)")),
       "feature 1: 'H_right' must be >= 0"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "P": 1.2)")),
       "feature 1: 'P' must be in [0, 1] (got 1.2)"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "P": -0.1)")),
       "feature 1: 'P' must be in [0, 1]"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "P": 0.1, "P_min": 0.2)")),
       "feature 1: needs P_min <= P <= P_max"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "P_min": 0.9, "P_max": 0.8)")),
       "feature 1: needs P_min <= P <= P_max"},
      {collection(good + "," + feature(R"("segment": "b", "W": 10, "H": 5)", "[[2.0, 48.0]]")),
       "feature 2: LineString has 1 point(s), needs at least 2"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5)", "[[2.0, 48.0], [2.0, 48.0]]")),
       "feature 1: LineString needs at least 2 distinct points"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5)", "[[2.0, 48.0], [2.0, 48.001]]", "Polygon")),
       "feature 1: geometry is a Polygon, not a LineString"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5)", "[[2.0, 48.0], [2.0, \"x\"]]")),
       "feature 1: point 2 is not [lon, lat]"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5)", "[[2.0, 48.0], [2.0, 91.0]]")),
       "feature 1: point 2 is outside the lon/lat range"},
      {collection(R"({"type": "Feature", "geometry": null, "properties": {"segment": "b", "W": 1, "H": 1}})"),
       "feature 1: no geometry object"},
      {collection(R"({"type": "Feature", "geometry": {"coordinates": []}, "properties": {}})"),
       "feature 1: geometry without a type"},
      {collection(
           R"({"type": "Feature", "geometry": {"type": "LineString", "coordinates": [[2, 48], [2, 49]]}})"),
       "feature 1: no 'properties' object"},
      {collection(feature(R"("W": 10, "H": 5)")), "feature 1: missing or empty 'segment'"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "origin": "guess")")),
       "feature 1: unknown section origin 'guess'"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "passes": 1.5)")),
       "feature 1: 'passes' must be a whole number"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "height_guessed": "yes")")),
       "feature 1: 'height_guessed' is not true/false"},
      {collection(feature(R"("segment": "b", "W": 10, "H": 5, "H_sigma": -1)")),
       "feature 1: 'H_sigma' must be >= 0"},
      {collection("3"), "feature 1 is not an object"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.text);
    const std::string e = error_of(c.text);
    EXPECT_NE(e.find(c.expected), std::string::npos) << e;
    EXPECT_EQ(e.rfind("sections GeoJSON: ", 0), 0u) << e;
  }
}

TEST(TrenchSections, ReadErrorsNameTheFile) {
  const auto path = (std::filesystem::temp_directory_path() / "urbantoll_bad_sections.geojson").string();
  {
    std::ofstream f(path);
    f << collection(feature(R"("segment": "b", "W": 10, "H": -1)"));
  }
  try {
    (void)urbantoll::trench::read_sections_geojson(path);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_NE(m.find("feature 1: 'H' must be >= 0"), std::string::npos) << m;
  }
  std::filesystem::remove(path);
  EXPECT_THROW((void)urbantoll::trench::read_sections_geojson(path), std::runtime_error);  // missing
}

}  // namespace
