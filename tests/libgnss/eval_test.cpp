// Evaluation: truth loading for the UrbanNav, smartLoc and generic CSV formats against the file
// text (geodetic -> ECEF by the closed-form formula here), malformed truth files, nearest-rank
// percentiles and the accuracy report counters.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/core/error.hpp"
#include "gnss/eval/accuracy.hpp"
#include "gnss/eval/truth.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

const std::string kData = URBANTOLL_TEST_DATA;
const std::string kUrbanNav = kData + "/urbannav-hk-tst-2019-drive/groundTruth_TST.csv";
const std::string kSmartLocGt = kData + "/smartloc-berlin-potsdamer-platz/Berlin_Potsdamer_Platz_GT.txt";

Eigen::Vector3d ecef_from_degrees(double lat_deg, double lon_deg, double h) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double lat = lat_deg * kDegToRad, lon = lon_deg * kDegToRad;
  const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1 - e2) + h) * std::sin(lat)};
}

std::vector<std::string> lines_of(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> out;
  std::string l;
  while (std::getline(in, l))
    if (l.find_first_not_of(" \t\r") != std::string::npos) out.push_back(l);
  return out;
}

using test::TempFile;

long load_error_line(const std::string& content, TruthFormat fmt) {
  TempFile t(content);
  try {
    Truth::load(t.str(), fmt);
  } catch (const ParseError& e) {
    EXPECT_EQ(e.file(), t.str());
    return e.line();
  }
  return -1;
}

TEST(Truth, UrbanNavFile) {
  const Truth t = Truth::load(kUrbanNav, TruthFormat::UrbanNav);
  const auto text = lines_of(kUrbanNav);
  ASSERT_EQ(text.size(), 485u);
  ASSERT_EQ(t.points().size(), 485u);
  for (std::size_t i = 0; i < text.size(); i += 37) {
    double week, tow, lat, lon, h;
    ASSERT_EQ(std::sscanf(text[i].c_str(), "%lf,%lf,%lf,%lf,%lf", &week, &tow, &lat, &lon, &h), 5);
    const TruthPoint* p = t.at(tow, 1e-6);
    ASSERT_NE(p, nullptr) << text[i];
    EXPECT_EQ(p->week, 2051);
    EXPECT_EQ(p->key_s, tow);
    EXPECT_LT((p->position_m - ecef_from_degrees(lat, lon, h)).norm(), 1e-6) << text[i];
  }
  EXPECT_EQ(t.points().front().key_s, 46701.0);
  EXPECT_EQ(t.points().back().key_s, 47185.0);
  for (std::size_t i = 1; i < t.points().size(); ++i) EXPECT_LT(t.points()[i - 1].key_s, t.points()[i].key_s);
  // Nearest lookup within tolerance.
  EXPECT_EQ(t.at(46701.4, 0.5)->key_s, 46701.0);
  EXPECT_EQ(t.at(46701.6, 0.5)->key_s, 46702.0);
  EXPECT_EQ(t.at(46700.7, 0.5)->key_s, 46701.0);
  EXPECT_EQ(t.at(46700.2, 0.5), nullptr);
  EXPECT_EQ(t.at(47186.0, 0.5), nullptr);
  EXPECT_EQ(t.at(47185.5, 0.5)->key_s, 47185.0);
}

TEST(Truth, SmartLocFile) {
  const Truth t = Truth::load(kSmartLocGt, TruthFormat::SmartLoc);
  const auto text = lines_of(kSmartLocGt);
  ASSERT_EQ(t.points().size(), text.size());
  ASSERT_EQ(text.size(), 1372u);
  for (std::size_t i = 0; i < text.size(); i += 101) {
    std::istringstream ss(text[i]);
    std::string tag, stamp, x, y, z;
    ss >> tag >> stamp >> x >> y >> z;
    ASSERT_EQ(tag, "point3");
    const TruthPoint* p = t.at(std::strtod(stamp.c_str(), nullptr), 1e-9);
    ASSERT_NE(p, nullptr);
    EXPECT_EQ(p->week, -1);
    EXPECT_EQ(p->position_m.x(), std::strtod(x.c_str(), nullptr));
    EXPECT_EQ(p->position_m.y(), std::strtod(y.c_str(), nullptr));
    EXPECT_EQ(p->position_m.z(), std::strtod(z.c_str(), nullptr));
  }
  EXPECT_EQ(t.points().front().key_s, 0.0);
  EXPECT_EQ(t.points().front().position_m.x(), 3785108.1107158);
  EXPECT_EQ(t.points().back().key_s, 282.7990000248);
  EXPECT_EQ(t.points().back().position_m.z(), 5037231.1206377);
}

TEST(Truth, CsvFormats) {
  // x,y,z with week, unsorted rows, extra column, CRLF line ends.
  TempFile xyz("week,tow,x,y,z,quality\r\n2051,20.5,1,2,3,9\r\n2051,10.0,4,5,6,9\r\n\r\n2052,15,7,8,9,1\r\n");
  const Truth a = Truth::load(xyz.str(), TruthFormat::Csv);
  ASSERT_EQ(a.points().size(), 3u);
  EXPECT_EQ(a.points()[0].key_s, 10.0);
  EXPECT_EQ(a.points()[0].position_m, Eigen::Vector3d(4, 5, 6));
  EXPECT_EQ(a.points()[1].week, 2052);
  EXPECT_EQ(a.points()[2].position_m, Eigen::Vector3d(1, 2, 3));
  // lat,lon,h in another column order, no week.
  TempFile geo("lat,h,lon,stamp\n22.30115538,6.59589290,114.17900033,3.25\n-33.5,100,151.0,1\n");
  const Truth b = Truth::load(geo.str(), TruthFormat::Csv);
  ASSERT_EQ(b.points().size(), 2u);
  EXPECT_EQ(b.points()[1].week, -1);
  EXPECT_EQ(b.points()[1].key_s, 3.25);
  EXPECT_LT((b.points()[1].position_m - ecef_from_degrees(22.30115538, 114.17900033, 6.59589290)).norm(),
            1e-6);
  EXPECT_LT((b.points()[0].position_m - ecef_from_degrees(-33.5, 151.0, 100.0)).norm(), 1e-6);
  EXPECT_EQ(truth_format_from_string("csv"), TruthFormat::Csv);
  EXPECT_EQ(truth_format_from_string("urbannav"), TruthFormat::UrbanNav);
  EXPECT_EQ(truth_format_from_string("smartloc"), TruthFormat::SmartLoc);
  EXPECT_THROW(truth_format_from_string("kml"), std::invalid_argument);
}

TEST(Truth, MalformedFiles) {
  EXPECT_EQ(
      load_error_line("2051,1,22.3,114.1,5\n2051,2,22.3,114.1,5\n2051,3,22.3,114.1\n", TruthFormat::UrbanNav),
      3);
  EXPECT_EQ(load_error_line("2051,1,22.3,114.1,5\n2051,2,22.3x,114.1,5\n", TruthFormat::UrbanNav), 2);
  EXPECT_EQ(load_error_line("2051,1,95.0,114.1,5\n", TruthFormat::UrbanNav), 1);
  EXPECT_EQ(load_error_line("2051,1,22.3,,5\n", TruthFormat::UrbanNav), 1);
  EXPECT_EQ(load_error_line("point3 0 1 2 3\n\npoint4 1 1 2 3\n", TruthFormat::SmartLoc), 3);
  EXPECT_EQ(load_error_line("point3 0 1 2 3\npoint3 1 1 2\n", TruthFormat::SmartLoc), 2);
  EXPECT_EQ(load_error_line("point3 0 1 2 3\npoint3 1 1 2 inf\n", TruthFormat::SmartLoc), 2);
  EXPECT_EQ(load_error_line("time,a,b,c\n1,2,3,4\n", TruthFormat::Csv), 1);  // header without position
  EXPECT_EQ(load_error_line("x,y,z\n1,2,3\n", TruthFormat::Csv), 1);         // header without time
  EXPECT_EQ(load_error_line("tow,x,y,z\n1,2,3,4\n2,3,4\n", TruthFormat::Csv), 3);
  EXPECT_EQ(load_error_line("tow,x,y,z\n1,2,3,4\n2,3,four,5\n", TruthFormat::Csv), 3);
  EXPECT_NE(load_error_line("", TruthFormat::Csv), -1);  // empty CSV: no header
  EXPECT_THROW(Truth::load("/nonexistent/truth.csv", TruthFormat::UrbanNav), ParseError);
}

TEST(Truth, CsvHeaderWithIncompleteXyzAndCompleteGeodetic) {
  // Regression: Truth::load(Csv) used to index the row with column -1 for this header.
  // Header "tow,x,lat,lon,h": x alone is not a position; lat,lon,h is. Expected: the geodetic
  // columns are used (or a ParseError), never a read of column -1.
  TempFile t("tow,x,lat,lon,h\n1,999,22.3,114.1,5\n");
  try {
    const Truth tr = Truth::load(t.str(), TruthFormat::Csv);
    ASSERT_EQ(tr.points().size(), 1u);
    EXPECT_LT((tr.points()[0].position_m - ecef_from_degrees(22.3, 114.1, 5.0)).norm(), 1e-6);
  } catch (const ParseError&) {
    SUCCEED();
  }
}

// --- accuracy statistics ------------------------------------------------------------------------

TEST(Accuracy, Percentiles) {
  const Percentiles odd = percentiles({3.0, 1.0, 2.0});
  EXPECT_EQ(odd.median, 2.0);
  EXPECT_EQ(odd.max, 3.0);
  EXPECT_EQ(odd.count, 3);
  const Percentiles even = percentiles({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(even.median, 2.5);
  EXPECT_EQ(even.p95, 4.0);  // ceil(0.95 * 4) = 4th value
  std::vector<double> hundred(100);
  std::iota(hundred.begin(), hundred.end(), 1.0);
  std::shuffle(hundred.begin(), hundred.end(), std::mt19937(3u));
  const Percentiles h = percentiles(hundred);
  EXPECT_EQ(h.p95, 95.0);
  EXPECT_EQ(h.median, 50.5);
  EXPECT_EQ(h.max, 100.0);
  EXPECT_EQ(h.count, 100);
  // Nearest rank for other sizes: smallest value with at least 95 % at or below it.
  for (int n : {1, 2, 7, 19, 20, 21, 40, 61, 1000}) {
    std::vector<double> v(static_cast<std::size_t>(n));
    std::iota(v.begin(), v.end(), 1.0);
    std::reverse(v.begin(), v.end());
    const Percentiles p = percentiles(v);
    int rank = 1;
    while (100 * rank < 95 * n) ++rank;  // integer arithmetic: rank = ceil(0.95 n)
    EXPECT_EQ(p.p95, static_cast<double>(rank)) << n;
    EXPECT_EQ(p.median, n % 2 ? (n + 1) / 2.0 : (n / 2 + n / 2 + 1) / 2.0) << n;
  }
  const Percentiles empty = percentiles({});
  EXPECT_EQ(empty.count, 0);
  EXPECT_EQ(empty.median, 0.0);
  EXPECT_EQ(empty.max, 0.0);
}

TEST(Accuracy, ReportCounting) {
  std::vector<ErrorSample> s;
  auto add = [&](bool fix, bool valid, double h, double v, double hpl, double vpl) {
    ErrorSample e;
    e.has_fix = fix;
    e.valid = valid;
    e.h_error_m = h;
    e.v_error_m = v;
    e.hpl_m = hpl;
    e.vpl_m = vpl;
    s.push_back(e);
  };
  add(false, false, 0, 0, 0, 0);     // no fix
  add(false, false, 0, 0, 0, 0);     // no fix
  add(true, false, 50, 80, 10, 10);  // unchecked fix beyond its (meaningless) PL: not counted
  add(true, false, 30, 5, 0, 0);
  add(true, true, 1, 2, 5, 5);
  add(true, true, 6, 2, 5, 5);  // H exceeds
  add(true, true, 2, 9, 5, 5);  // V exceeds
  add(true, true, 7, 8, 5, 5);  // both
  add(true, true, 5, 5, 5, 5);  // equal is not exceeding
  add(true, true, 3, 1, 20, 20);
  const AccuracyReport r = accuracy_report(s);
  EXPECT_EQ(r.truth_epochs, 10);
  EXPECT_EQ(r.fixes, 8);
  EXPECT_DOUBLE_EQ(r.availability_pct, 80.0);
  EXPECT_EQ(r.valid_fixes, 6);
  EXPECT_DOUBLE_EQ(r.valid_pct, 60.0);
  EXPECT_EQ(r.hpl_exceeded, 2);
  EXPECT_EQ(r.vpl_exceeded, 2);
  EXPECT_NEAR(r.hpl_exceeded_pct, 100.0 * 2 / 6, 1e-12);
  EXPECT_NEAR(r.vpl_exceeded_pct, 100.0 * 2 / 6, 1e-12);
  // Horizontal statistics over all fixes: {50, 30, 1, 6, 2, 7, 5, 3}.
  EXPECT_EQ(r.horizontal.count, 8);
  EXPECT_EQ(r.horizontal.median, 5.5);
  EXPECT_EQ(r.horizontal.max, 50.0);
  EXPECT_EQ(r.horizontal.p95, 50.0);
  EXPECT_EQ(r.vertical.max, 80.0);
  // Valid fixes only: {1, 6, 2, 7, 5, 3}.
  EXPECT_EQ(r.horizontal_valid.count, 6);
  EXPECT_EQ(r.horizontal_valid.median, 4.0);
  EXPECT_EQ(r.horizontal_valid.max, 7.0);

  const AccuracyReport none = accuracy_report({});
  EXPECT_EQ(none.truth_epochs, 0);
  EXPECT_EQ(none.availability_pct, 0.0);
  EXPECT_EQ(none.hpl_exceeded_pct, 0.0);
}

}  // namespace
}  // namespace urbantoll::gnss
