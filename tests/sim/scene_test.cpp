// Tests of the synthetic scenes: canyon geometry (facades at +-W/2, heights, gaps, segments),
// grid and paper sites (connected networks, buildings off the carriageways, seeded heights,
// determinism), and errors for unknown names and bad parameters.
#include "sim/scene/scene.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <queue>
#include <set>
#include <stdexcept>
#include <string>

namespace {

using urbantoll::map::CityMap;
using urbantoll::sim::make_scene;

constexpr double kDeg = std::numbers::pi / 180.0;

bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const auto& a = poly[i];
    const auto& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

bool in_any_building(const CityMap& m, const Eigen::Vector2d& p) {
  for (const auto& b : m.buildings) {
    if (inside(b.footprint_en_m, p)) return true;
  }
  return false;
}

double signed_area(const std::vector<Eigen::Vector2d>& r) {
  double a = 0.0;
  for (std::size_t i = 0; i < r.size(); ++i) {
    const auto& p = r[i];
    const auto& q = r[(i + 1) % r.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * a;
}

// Every node reachable from node 0 and node 0 reachable from every node, following travel rules.
bool strongly_connected(const CityMap& m) {
  const std::size_t n = m.nodes.size();
  std::vector<std::vector<std::uint32_t>> fwd(n), bwd(n);
  for (const auto& s : m.segments) {
    fwd[s.from_node].push_back(s.to_node);
    bwd[s.to_node].push_back(s.from_node);
    if (!s.oneway) {
      fwd[s.to_node].push_back(s.from_node);
      bwd[s.from_node].push_back(s.to_node);
    }
  }
  auto all_reached = [n](const std::vector<std::vector<std::uint32_t>>& g) {
    std::vector<bool> seen(n, false);
    std::queue<std::uint32_t> q;
    q.push(0);
    seen[0] = true;
    std::size_t count = 1;
    while (!q.empty()) {
      const auto u = q.front();
      q.pop();
      for (auto v : g[u]) {
        if (!seen[v]) {
          seen[v] = true;
          ++count;
          q.push(v);
        }
      }
    }
    return count == n;
  };
  return n > 0 && all_reached(fwd) && all_reached(bwd);
}

// Distance from p to the segment ab.
double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + t * ab)).norm();
}

void expect_identical(const CityMap& a, const CityMap& b) {
  ASSERT_EQ(a.buildings.size(), b.buildings.size());
  ASSERT_EQ(a.segments.size(), b.segments.size());
  ASSERT_EQ(a.nodes.size(), b.nodes.size());
  for (std::size_t i = 0; i < a.buildings.size(); ++i) {
    EXPECT_EQ(a.buildings[i].height_m, b.buildings[i].height_m);
    ASSERT_EQ(a.buildings[i].footprint_en_m.size(), b.buildings[i].footprint_en_m.size());
    for (std::size_t k = 0; k < a.buildings[i].footprint_en_m.size(); ++k) {
      EXPECT_EQ(a.buildings[i].footprint_en_m[k], b.buildings[i].footprint_en_m[k]);
    }
  }
  for (std::size_t i = 0; i < a.segments.size(); ++i) {
    EXPECT_EQ(a.segments[i].id, b.segments[i].id);
    EXPECT_EQ(a.segments[i].from_node, b.segments[i].from_node);
    EXPECT_EQ(a.segments[i].to_node, b.segments[i].to_node);
  }
  for (std::size_t i = 0; i < a.nodes.size(); ++i) EXPECT_EQ(a.nodes[i].en_m, b.nodes[i].en_m);
}

TEST(SceneCanyon, FacadesAtHalfWidthHeightsAndGaps) {
  const CityMap m = make_scene("canyon:20,30,400", nullptr, 1);
  ASSERT_FALSE(m.buildings.empty());
  std::vector<std::pair<double, double>> north, south;  // east extent of each building per side
  for (const auto& b : m.buildings) {
    EXPECT_EQ(b.height_m, 30.0);
    EXPECT_EQ(b.height_source, urbantoll::map::HeightSource::Scene);
    ASSERT_EQ(b.footprint_en_m.size(), 4u);
    EXPECT_GT(signed_area(b.footprint_en_m), 0.0);  // counter-clockwise
    double min_abs_n = 1e9, min_e = 1e9, max_e = -1e9;
    int sign = 0;
    for (const auto& p : b.footprint_en_m) {
      min_abs_n = std::min(min_abs_n, std::abs(p.y()));
      min_e = std::min(min_e, p.x());
      max_e = std::max(max_e, p.x());
      EXPECT_GE(std::abs(p.y()), 10.0 - 1e-9);
      EXPECT_LE(std::abs(p.x()), 200.0 + 1e-9);
      sign = p.y() > 0 ? 1 : -1;
    }
    EXPECT_NEAR(min_abs_n, 10.0, 1e-9);  // facade exactly at W/2
    (sign > 0 ? north : south).push_back({min_e, max_e});
  }
  ASSERT_EQ(north.size(), south.size());
  EXPECT_GE(north.size(), 5u);
  for (auto* side : {&north, &south}) {
    std::sort(side->begin(), side->end());
    EXPECT_NEAR(side->front().first, -200.0, 1e-9);
    for (std::size_t i = 1; i < side->size(); ++i) {
      EXPECT_NEAR((*side)[i].first - (*side)[i - 1].second, 5.0, 1e-9);      // default gap
      EXPECT_LE((*side)[i - 1].second - (*side)[i - 1].first, 40.0 + 1e-9);  // default block length
    }
  }
  // Road: 8 segments of 50 m along the centre line, two-way, ids canyon:0..7, chained.
  ASSERT_EQ(m.segments.size(), 8u);
  double total_m = 0.0;
  for (std::size_t k = 0; k < m.segments.size(); ++k) {
    const auto& s = m.segments[k];
    EXPECT_EQ(s.id, "canyon:" + std::to_string(k));
    EXPECT_FALSE(s.oneway);
    EXPECT_NEAR(s.length_m, 50.0, 1e-9);
    EXPECT_NEAR(m.nodes[s.from_node].en_m.y(), 0.0, 1e-9);
    EXPECT_LE(s.width_m, 20.0);
    if (k > 0) {
      EXPECT_EQ(s.from_node, m.segments[k - 1].to_node);
    }
    total_m += s.length_m;
  }
  EXPECT_NEAR(total_m, 400.0, 1e-9);
  ASSERT_EQ(m.segments_at_node.size(), m.nodes.size());
  EXPECT_EQ(m.segments_at_node[1].size(), 2u);
}

TEST(SceneCanyon, AzimuthAndOptionalParameters) {
  // North-south street, blocks of 60 m with 10 m gaps, 8 m deep.
  const CityMap m = make_scene("canyon:16,12,300,0,60,10,8", nullptr, 1);
  std::vector<std::pair<double, double>> east;
  for (const auto& b : m.buildings) {
    double min_abs_e = 1e9, max_abs_e = 0.0, lo = 1e9, hi = -1e9;
    for (const auto& p : b.footprint_en_m) {
      min_abs_e = std::min(min_abs_e, std::abs(p.x()));
      max_abs_e = std::max(max_abs_e, std::abs(p.x()));
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
    EXPECT_NEAR(min_abs_e, 8.0, 1e-9);
    EXPECT_NEAR(max_abs_e, 16.0, 1e-9);
    EXPECT_EQ(b.height_m, 12.0);
    if (b.footprint_en_m[0].x() > 0) east.push_back({lo, hi});
  }
  std::sort(east.begin(), east.end());
  ASSERT_EQ(east.size(), 5u);  // 60+10 pitch over 300 m: 4 full blocks and a 20 m one
  EXPECT_NEAR(east[1].first - east[0].second, 10.0, 1e-9);
  EXPECT_NEAR(east.back().second - east.back().first, 20.0, 1e-9);
  EXPECT_EQ(m.segments.size(), 6u);  // 300 m / 50 m
  for (const auto& n : m.nodes) EXPECT_NEAR(n.en_m.x(), 0.0, 1e-9);
  const urbantoll::gnss::Geodetic o{45.0 * kDeg, 5.0 * kDeg, 300.0};
  EXPECT_EQ(make_scene("canyon:20,30,400", &o, 1).origin.height_m, 300.0);
}

TEST(SceneGrid, ConnectedOffTheRoadsSeededAndDeterministic) {
  const CityMap a = make_scene("grid:3,2,80,15,20,5", nullptr, 7);
  const CityMap b = make_scene("grid:3,2,80,15,20,5", nullptr, 7);
  const CityMap c = make_scene("grid:3,2,80,15,20,5", nullptr, 8);
  expect_identical(a, b);
  EXPECT_TRUE(strongly_connected(a));
  int junctions = 0;
  for (const auto& l : a.segments_at_node) junctions += l.size() >= 3 ? 1 : 0;
  EXPECT_EQ(junctions, 4 * 3);  // (NX+1) x (NY+1) crossings
  for (const auto& s : a.segments) {
    EXPECT_LE(s.length_m, 50.0 + 1e-9);
    EXPECT_TRUE(s.id.rfind("grid:h", 0) == 0 || s.id.rfind("grid:v", 0) == 0) << s.id;
  }
  for (const auto& bl : a.buildings) {
    EXPECT_GE(bl.height_m, 15.0);
    EXPECT_LT(bl.height_m, 25.0);
    for (const auto& p : bl.footprint_en_m) {
      for (const auto& s : a.segments) {
        EXPECT_GE(distance_to_segment(p, a.nodes[s.from_node].en_m, a.nodes[s.to_node].en_m), 7.5 - 1e-6);
      }
    }
  }
  ASSERT_EQ(a.buildings.size() > 0, true);
  int differ = 0;
  for (std::size_t i = 0; i < std::min(a.buildings.size(), c.buildings.size()); ++i) {
    differ += a.buildings[i].height_m != c.buildings[i].height_m ? 1 : 0;
  }
  EXPECT_GT(differ, 10);
  EXPECT_NO_THROW((void)make_scene("grid", nullptr, 1));
}

struct SiteExpect {
  const char* name;
  double lat_deg, lon_deg;
  double h_min_m, h_max_m;
  double main_street_w_m;  // facade width of street h1
};

class ScenePaperSite : public ::testing::TestWithParam<SiteExpect> {};

TEST_P(ScenePaperSite, NetworkBuildingsGapsAndSeeds) {
  const SiteExpect e = GetParam();
  const CityMap m = make_scene(e.name, nullptr, 42);
  EXPECT_NEAR(m.origin.lat_rad / kDeg, e.lat_deg, 1e-9);
  EXPECT_NEAR(m.origin.lon_rad / kDeg, e.lon_deg, 1e-9);
  EXPECT_TRUE(strongly_connected(m)) << e.name;
  int junctions = 0;
  for (const auto& l : m.segments_at_node) junctions += l.size() >= 3 ? 1 : 0;
  EXPECT_GE(junctions, 9);
  std::set<std::string> ids;
  for (const auto& s : m.segments) EXPECT_TRUE(ids.insert(s.id).second) << s.id;
  EXPECT_GE(m.buildings.size(), 50u);
  for (const auto& b : m.buildings) {
    EXPECT_GE(b.height_m, e.h_min_m);
    EXPECT_LT(b.height_m, e.h_max_m);
    EXPECT_GT(signed_area(b.footprint_en_m), 0.0);
    for (const auto& p : b.footprint_en_m) {
      for (const auto& s : m.segments) {
        EXPECT_GE(distance_to_segment(p, m.nodes[s.from_node].en_m, m.nodes[s.to_node].en_m), 0.5 * s.width_m)
            << e.name << " building " << b.id << " on road " << s.id;
      }
    }
  }
  // Along the main street (h1), 0.5 m behind the north facade and away from junctions: both
  // built and open points (gaps between buildings).
  int built = 0, open = 0;
  for (const auto& s : m.segments) {
    if (s.id.find(":h1:") == std::string::npos) continue;
    const Eigen::Vector2d a = m.nodes[s.from_node].en_m, b = m.nodes[s.to_node].en_m;
    const Eigen::Vector2d dir = (b - a).normalized();
    const Eigen::Vector2d left(-dir.y(), dir.x());
    for (double t = 0.5; t < s.length_m; t += 1.0) {
      const Eigen::Vector2d centre = a + t * dir;
      bool near_junction = false;
      for (std::size_t n = 0; n < m.nodes.size(); ++n) {
        if (m.segments_at_node[n].size() >= 3 && (m.nodes[n].en_m - centre).norm() < 20.0)
          near_junction = true;
      }
      if (near_junction) continue;
      for (double side : {1.0, -1.0}) {
        const Eigen::Vector2d probe = centre + side * (0.5 * e.main_street_w_m + 0.5) * left;
        (in_any_building(m, probe) ? built : open) += 1;
      }
    }
  }
  EXPECT_GT(built, 100) << e.name;
  EXPECT_GT(open, 0) << e.name;
  EXPECT_LT(open, built) << e.name;

  expect_identical(m, make_scene(e.name, nullptr, 42));
  const CityMap other = make_scene(e.name, nullptr, 43);
  int differ = 0;
  for (std::size_t i = 0; i < std::min(m.buildings.size(), other.buildings.size()); ++i) {
    differ += m.buildings[i].height_m != other.buildings[i].height_m ? 1 : 0;
  }
  EXPECT_GT(differ, 20) << e.name;
}

INSTANTIATE_TEST_SUITE_P(Scene, ScenePaperSite,
                         ::testing::Values(SiteExpect{"nantes", 47.2336, -1.5780, 6.0, 10.0, 10.0},
                                           SiteExpect{"paris-xii", 48.8406, 2.3876, 15.0, 24.0, 24.0},
                                           SiteExpect{"grands-boulevards", 48.8710, 2.3467, 20.0, 25.0, 30.0},
                                           SiteExpect{"toulouse", 43.6045, 1.4440, 15.0, 20.0, 14.0}),
                         [](const auto& param_info) {
                           std::string n = param_info.param.name;
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

TEST(SceneErrors, UnknownNamesAndBadParametersListValidNames) {
  for (const char* bad : {"manhattan", "canyon", "canyon:20,30", "canyon:a,30,400", "canyon:-5,30,400",
                          "canyon:20,30,400,90,40,5,15,1", "canyon:20,0,400", "grid:0", "grid:2.5,2",
                          "grid:2,2,80,15,20,25", "nantes:3", ""}) {
    try {
      (void)make_scene(bad, nullptr, 1);
      ADD_FAILURE() << "no error for '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find("nantes"), std::string::npos) << msg;
      EXPECT_NE(msg.find("canyon:W,H,L"), std::string::npos) << msg;
      EXPECT_NE(msg.find("toulouse"), std::string::npos) << msg;
    }
  }
}

}  // namespace
