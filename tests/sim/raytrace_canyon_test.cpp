// The ray tracer against the image-method closed form of a very long straight street: two
// parallel walls, receiver anywhere across the street, a grid of azimuths and elevations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "raytrace_test_scenes.hpp"
#include "sim/raytrace/ray_tracer.hpp"

namespace urbantoll::sim {
namespace {

using raytrace_test::box_building;
using raytrace_test::sat_dir;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kHalfLengthM = 20000.0;  // "infinite": 40 km of street
constexpr double kRangeM = 200.0;         // RayTracerOptions::max_reflection_distance_m default
constexpr double kRxUpM = 1.5;

// The street runs east-west: the south wall is the north facade (normal +north) at north = 0, of
// height hs; the north wall is the south facade (normal -north) at north = W, of height hn. The
// receiver is at north = P (0 < P < W). A satellite at math azimuth az has v = |sin az| > 0 across
// the street and u = cos az along it.
//
// Sides: the direct ray goes towards the satellite, so it meets the wall on the satellite's side
// (north wall if sin az > 0). A wall can only be the last reflector (next to the sky) if its front
// faces the satellite, i.e. the wall OPPOSITE the satellite ("lit"). Reflections alternate walls,
// so going back from the sky: k = 1 lit; k = 2 other (receiver side), lit; k = 3 lit, other, lit.
// Let p_lit be the receiver's distance to the lit wall and p_other = W - p_lit.
//
// Images: mirroring the receiver in the walls of the sequence (receiver side first) gives the
// image at lateral offset 2 p_lit (k = 1), 2 W (k = 2) and 2 (p_lit + W) (k = 3) behind the lit
// wall's side, measured along the cross-street direction towards the satellite. For a plane wave
// the extra path is that offset projected on the arrival direction: offset * v * cos(el).
//
// Heights: the unfolded path is one straight ascending line; after a lateral travel y it has gone
// y / v horizontally and is at kRxUpM + (y / v) tan(el). The reflection at lateral travel y on a
// wall of height h needs that to be < h; the final leg must then clear the wall on the satellite's
// side (>= its height) where it crosses it, one street width W after the last reflection.
// Each reflection point must also be within kRangeM of the receiver (horizontally).
struct Street {
  double w, p, hs, hn;
};

struct Expected {
  bool los = false;
  std::vector<std::pair<int, double>> paths;  // (reflections, extra), sorted by extra
  std::vector<std::vector<int>> walls;        // per path, 0 = south wall, 1 = north wall, receiver side first
  double margin = 1e9;                        // closest call of any inequality (skip if tiny)
};

Expected closed_form(const Street& s, double az, double el) {
  Expected e;
  const double v = std::abs(std::sin(az)), u = std::abs(std::cos(az));
  const double t = std::tan(el);
  const bool sat_north = std::sin(az) > 0.0;
  const double p_lit = sat_north ? s.p : s.w - s.p;  // lit wall: south wall when the satellite is north
  const double p_other = s.w - p_lit;
  const double h_other = sat_north ? s.hn : s.hs;
  const int lit = sat_north ? 0 : 1, other = 1 - lit;
  auto up = [&](double lateral_m) { return kRxUpM + lateral_m / v * t; };
  auto note = [&](double m) { e.margin = std::min(e.margin, std::abs(m)); };

  const double los_margin = up(p_other) - h_other;
  note(los_margin);
  e.los = los_margin >= 0.0;

  // (lateral travel at each reflection, wall of each reflection, lateral travel at the escape)
  struct Seq {
    std::vector<double> at;
    std::vector<int> wall;
    double escape;
    double offset;
  };
  const std::vector<Seq> seqs = {
      {{p_lit}, {lit}, p_lit + s.w, 2.0 * p_lit},
      {{p_other, p_other + s.w}, {other, lit}, p_other + 2.0 * s.w, 2.0 * s.w},
      {{p_lit, p_lit + s.w, p_lit + 2.0 * s.w}, {lit, other, lit}, p_lit + 3.0 * s.w, 2.0 * (p_lit + s.w)},
  };
  for (const Seq& q : seqs) {
    bool ok = true;
    for (std::size_t k = 0; k < q.at.size(); ++k) {
      const double h = q.wall[k] == 0 ? s.hs : s.hn;
      const double m_height = h - up(q.at[k]);
      const double along_m = q.at[k] / v * u;
      const double across_m = q.wall[k] == 0 ? s.p : s.w - s.p;
      const double m_range = kRangeM - std::hypot(along_m, across_m);
      note(m_height);
      note(m_range);
      ok = ok && m_height > 0.0 && m_range > 0.0;
    }
    const double m_escape = up(q.escape) - h_other;  // the escape crosses the satellite-side wall
    note(m_escape);
    ok = ok && m_escape >= 0.0;
    if (!ok) continue;
    std::vector<int> walls(q.wall);
    e.paths.emplace_back(static_cast<int>(q.at.size()), q.offset * v * std::cos(el));
    e.walls.push_back(walls);
  }
  // Sort both by extra path.
  std::vector<std::size_t> order(e.paths.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return e.paths[a].second < e.paths[b].second; });
  Expected sorted = e;
  for (std::size_t i = 0; i < order.size(); ++i) {
    sorted.paths[i] = e.paths[order[i]];
    sorted.walls[i] = e.walls[order[i]];
  }
  return sorted;
}

TEST(RayTracerCanyon, MatchesImageMethodClosedForm) {
  int compared = 0, skipped = 0, with_paths[4] = {0, 0, 0, 0}, los_count = 0;
  for (const double w : {12.0, 25.0}) {
    for (const auto& [hs, hn] : {std::pair{20.0, 35.0}, std::pair{45.0, 15.0}}) {
      const double back_m = 30.0;
      const RayTracer tracer({box_building(-kHalfLengthM, -back_m, kHalfLengthM, 0.0, hs),
                              box_building(-kHalfLengthM, w, kHalfLengthM, w + back_m, hn)});
      int south_wall = -1, north_wall = -1;
      for (std::size_t i = 0; i < tracer.facade_count(); ++i) {
        const FacadeInfo f = tracer.facade(i);
        if (f.building == 0 && f.normal_en.y() > 0.5) south_wall = static_cast<int>(i);
        if (f.building == 1 && f.normal_en.y() < -0.5) north_wall = static_cast<int>(i);
      }
      ASSERT_GE(south_wall, 0);
      ASSERT_GE(north_wall, 0);
      for (const double frac : {0.15, 0.5, 0.8}) {
        const Street s{w, frac * w, hs, hn};
        const Eigen::Vector3d rx(0.0, s.p, kRxUpM);
        for (double az_deg = 7.0; az_deg < 360.0; az_deg += 11.0) {
          for (double el_deg = 2.0; el_deg < 89.0; el_deg += 3.5) {
            const double az = az_deg * kDeg, el = el_deg * kDeg;
            const Expected e = closed_form(s, az, el);
            if (e.margin < 1e-6) {
              ++skipped;
              continue;
            }
            const TraceResult r = tracer.trace(rx, sat_dir(az, el));
            const std::string where = "W=" + std::to_string(w) + " P=" + std::to_string(s.p) +
                                      " hs=" + std::to_string(hs) + " az=" + std::to_string(az_deg) +
                                      " el=" + std::to_string(el_deg);
            ++compared;
            los_count += e.los;
            EXPECT_EQ(r.los, e.los) << where;
            ASSERT_EQ(r.n_paths, static_cast<int>(e.paths.size())) << where;
            for (std::size_t k = 0; k < e.paths.size(); ++k) {
              const ReflectedPath& got = r.paths[k];
              EXPECT_EQ(got.reflections, e.paths[k].first) << where;
              EXPECT_NEAR(got.extra_m, e.paths[k].second, 1e-6) << where;
              for (int j = 0; j < 3; ++j) {
                const int want =
                    j < e.paths[k].first
                        ? (e.walls[k][static_cast<std::size_t>(j)] == 0 ? south_wall : north_wall)
                        : -1;
                EXPECT_EQ(got.facade[static_cast<std::size_t>(j)], want) << where << " path " << k;
              }
              ++with_paths[e.paths[k].first];
            }
          }
        }
      }
    }
  }
  // The grid must exercise every case, or the comparison proves little.
  EXPECT_GT(compared, 5000);
  EXPECT_LT(skipped, compared / 100);
  EXPECT_GT(los_count, 500);
  EXPECT_GT(compared - los_count, 500);
  EXPECT_GT(with_paths[1], 300);
  EXPECT_GT(with_paths[2], 300);
  EXPECT_GT(with_paths[3], 300);
  std::printf("canyon: %d compared (%d LOS), %d skipped at ties; paths with 1/2/3 reflections: %d/%d/%d\n",
              compared, los_count, skipped, with_paths[1], with_paths[2], with_paths[3]);
}

}  // namespace
}  // namespace urbantoll::sim
