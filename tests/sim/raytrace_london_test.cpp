// The ray tracer on the London OpenStreetMap extract against the independent brute force: every
// reported path valid, and how often the shortest valid path of an NLOS satellite is found.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "raytrace_brute_force.hpp"
#include "raytrace_test_scenes.hpp"
#include "sim/raytrace/ray_tracer.hpp"
#include "tolling/map/osm_import.hpp"

namespace urbantoll::sim {
namespace {

using raytrace_test::kDeg;
using raytrace_test::Wall;

// Cheap necessary geometry of a 1- or 2-facade sequence (images, reflection points inside the
// segments with a margin, satellite lights the last): false only when validate would fail.
bool geometry_possible(const std::vector<Wall>& walls, int a, int b, const Eigen::Vector2d& rx,
                       const Eigen::Vector2d& u) {
  const Wall& wa = walls[static_cast<std::size_t>(a)];
  const Eigen::Vector2d i1 = rx - 2.0 * (rx - wa.a).dot(wa.n) * wa.n;
  const Wall& last = b < 0 ? wa : walls[static_cast<std::size_t>(b)];
  const Eigen::Vector2d ik = b < 0 ? i1 : Eigen::Vector2d(i1 - 2.0 * (i1 - last.a).dot(last.n) * last.n);
  auto on_segment = [](const Wall& w, const Eigen::Vector2d& p, const Eigen::Vector2d& d,
                       Eigen::Vector2d& hit) {
    const Eigen::Vector2d e = w.b - w.a;
    const double den = raytrace_test::cross(d, e);
    if (std::abs(den) < 1e-12) return false;
    const double s = raytrace_test::cross(w.a - p, e) / den, t = raytrace_test::cross(w.a - p, d) / den;
    hit = p + s * d;
    return s > -1e-3 && t > -1e-3 && t < 1.0 + 1e-3;
  };
  Eigen::Vector2d p2;
  if (!on_segment(last, ik, u, p2)) return false;
  if (b < 0) return true;
  Eigen::Vector2d p1;
  return on_segment(wa, p2, (i1 - p2).normalized(), p1);
}

TEST(RayTracerLondon, ReportedPathsValidAndShortestNlosPathFound) {
  const map::CityMap city =
      map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm");
  ASSERT_GT(city.buildings.size(), 100u);
  ASSERT_FALSE(city.segments.empty());
  const std::vector<Wall> walls = raytrace_test::walls_of(city.buildings);
  RayTracerOptions options;  // default tolerance, automatic search, 3 bounces
  const RayTracer tracer3(city.buildings, options);
  options.max_bounces = 2;
  const RayTracer tracer2(city.buildings, options);
  ASSERT_EQ(tracer3.facade_count(), walls.size());
  std::mt19937 rng(20261215);
  std::uniform_real_distribution<double> unit(0.0, 1.0), az(0.0, 2.0 * std::numbers::pi), el(5.0, 75.0);
  std::uniform_int_distribution<std::size_t> pick(0, city.segments.size() - 1);
  int cases = 0, los_checked = 0, nlos = 0, nlos_with_path = 0, found2 = 0, found3 = 0, ambiguous = 0;
  int reported = 0;
  std::vector<int> near;
  for (int rxi = 0; rxi < 400; ++rxi) {
    const auto& seg = city.segments[pick(rng)];
    const Eigen::Vector2d a = city.nodes[seg.from_node].en_m, b = city.nodes[seg.to_node].en_m;
    const Eigen::Vector2d p = a + unit(rng) * (b - a);
    if (tracer3.inside_building(p)) continue;
    const Eigen::Vector3d rx(p.x(), p.y(), 1.5);
    // Necessary for a reflector: within range, taller than the receiver, receiver-side or not.
    near.clear();
    for (std::size_t i = 0; i < walls.size(); ++i) {
      const Wall& w = walls[i];
      const Eigen::Vector2d e = w.b - w.a;
      const double t = std::clamp((p - w.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
      if ((w.a + t * e - p).norm() <= raytrace_test::kRangeM && w.h > rx.z())
        near.push_back(static_cast<int>(i));
    }
    for (int si = 0; si < 8; ++si) {
      const Eigen::Vector3d to_sat = raytrace_test::sat_dir(az(rng), el(rng) * kDeg);
      const Eigen::Vector2d u = to_sat.head<2>().normalized();
      const TraceResult r3 = tracer3.trace(rx, to_sat);
      const TraceResult r2 = tracer2.trace(rx, to_sat);
      ++cases;
      // Every reported path is valid for the brute force, with the same extra length.
      for (const TraceResult* r : {&r3, &r2})
        for (int k = 0; k < r->n_paths; ++k) {
          const ReflectedPath& got = r->paths[static_cast<std::size_t>(k)];
          std::vector<int> seq(got.facade.begin(), got.facade.begin() + got.reflections);
          double extra = 0.0;
          const raytrace_test::Verdict v = raytrace_test::validate(walls, seq, rx, to_sat, extra);
          EXPECT_FALSE(v.failed) << "rx " << rxi << " sat " << si << " path " << k;
          if (!v.ambiguous) {
            EXPECT_NEAR(got.extra_m, extra, 1e-6);
          }
          ++reported;
        }
      raytrace_test::Verdict los;
      raytrace_test::check_free(walls, p, rx.z(), u, to_sat.z() / to_sat.head<2>().norm(),
                                std::numeric_limits<double>::infinity(), los);
      if (!los.ambiguous) {
        EXPECT_EQ(r3.los, !los.failed);
        ++los_checked;
      }
      if (los.ambiguous || !los.failed) continue;
      // NLOS: the brute force's shortest valid path of 1 or 2 reflections.
      ++nlos;
      double best = std::numeric_limits<double>::infinity();
      bool amb = false;
      for (int fa : near) {
        const Wall& wa = walls[static_cast<std::size_t>(fa)];
        if (wa.n.dot(p - wa.a) <= 0.0) continue;
        for (int j = -1; j < static_cast<int>(near.size()); ++j) {
          const int fb = j < 0 ? -1 : near[static_cast<std::size_t>(j)];
          if (fb == fa) continue;
          if (walls[static_cast<std::size_t>(fb < 0 ? fa : fb)].n.dot(u) <= 0.0) continue;
          if (!geometry_possible(walls, fa, fb, p, u)) continue;
          std::vector<int> seq{fa};
          if (fb >= 0) seq.push_back(fb);
          double extra = 0.0;
          const raytrace_test::Verdict v = raytrace_test::validate(walls, seq, rx, to_sat, extra);
          if (v.failed) continue;
          if (v.ambiguous) {
            amb = true;
            continue;
          }
          best = std::min(best, extra);
        }
      }
      if (amb) {
        ++ambiguous;
        continue;
      }
      if (!std::isfinite(best)) continue;
      ++nlos_with_path;
      // Found: the tracer's shortest path is the brute force's (or shorter, with 3 bounces).
      if (r2.n_paths > 0 && std::abs(r2.paths[0].extra_m - best) < 1e-6) ++found2;
      if (r3.n_paths > 0 && r3.paths[0].extra_m < best + 1e-6) ++found3;
    }
  }
  std::printf(
      "london: %d cases, LOS checked %d, %d NLOS (%d ambiguous skipped), %d with a valid 1-2 reflection "
      "path; "
      "shortest found: 2 bounces %d (%.1f %%), 3 bounces %d (%.1f %%); %d reported paths checked\n",
      cases, los_checked, nlos, ambiguous, nlos_with_path, found2,
      100.0 * found2 / std::max(1, nlos_with_path), found3, 100.0 * found3 / std::max(1, nlos_with_path),
      reported);
  EXPECT_GT(cases, 2500);
  EXPECT_GT(nlos_with_path, 100);
  EXPECT_GE(found2, nlos_with_path * 95 / 100);
  EXPECT_GE(found3, nlos_with_path * 95 / 100);
}

TEST(RayTracerLondon, AutomaticSearchAndConcurrentBeamsAgreeWithSerial) {
  const map::CityMap city =
      map::load_osm(std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm");
  const RayTracer tracer(city.buildings);
  EXPECT_EQ(tracer.search(), ReflectionSearch::FacadeBeams);  // OSM: many orientation classes
  const RayTracer grid(
      {raytrace_test::box_building(0, 0, 30, 30, 20), raytrace_test::box_building(45, 0, 80, 30, 25)});
  EXPECT_EQ(grid.search(), ReflectionSearch::Orientations);
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> unit(0.0, 1.0), az(0.0, 2.0 * std::numbers::pi), el(5.0, 80.0);
  std::uniform_int_distribution<std::size_t> pick(0, city.segments.size() - 1);
  std::vector<Eigen::Vector3d> rx;
  std::vector<std::vector<Eigen::Vector3d>> sky;
  while (rx.size() < 64) {
    const auto& seg = city.segments[pick(rng)];
    const Eigen::Vector2d p = city.nodes[seg.from_node].en_m +
                              unit(rng) * (city.nodes[seg.to_node].en_m - city.nodes[seg.from_node].en_m);
    if (tracer.inside_building(p)) continue;
    rx.emplace_back(p.x(), p.y(), 1.5);
    sky.emplace_back();
    for (int k = 0; k < 12; ++k) sky.back().push_back(raytrace_test::sat_dir(az(rng), el(rng) * kDeg));
  }
  auto run = [&](std::size_t i0, std::size_t step, std::vector<std::vector<TraceResult>>& out) {
    for (std::size_t i = i0; i < rx.size(); i += step) tracer.trace_all(rx[i], sky[i], out[i]);
  };
  std::vector<std::vector<TraceResult>> serial(rx.size(), std::vector<TraceResult>(12)), parallel = serial;
  run(0, 1, serial);
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 4; ++t) threads.emplace_back([&, t] { run(t, 4, parallel); });
  for (auto& th : threads) th.join();
  int paths = 0;
  for (std::size_t i = 0; i < rx.size(); ++i)
    for (std::size_t k = 0; k < 12; ++k) {
      const TraceResult& a = serial[i][k];
      const TraceResult& b = parallel[i][k];
      ASSERT_EQ(a.los, b.los);
      ASSERT_EQ(a.n_paths, b.n_paths);
      for (int j = 0; j < a.n_paths; ++j) {
        EXPECT_EQ(a.paths[static_cast<std::size_t>(j)].facade, b.paths[static_cast<std::size_t>(j)].facade);
        EXPECT_EQ(a.paths[static_cast<std::size_t>(j)].extra_m, b.paths[static_cast<std::size_t>(j)].extra_m);
      }
      // trace_all agrees with trace.
      const TraceResult c = tracer.trace(rx[i], sky[i][k]);
      ASSERT_EQ(c.n_paths, a.n_paths);
      paths += a.n_paths;
    }
  EXPECT_GT(paths, 50);
}

}  // namespace
}  // namespace urbantoll::sim
