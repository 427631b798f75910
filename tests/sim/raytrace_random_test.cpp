// Random scenes: every path the tracer reports is re-derived by an independent image-method
// construction and brute-force occlusion over all building edges, and no valid path is missing.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "raytrace_brute_force.hpp"
#include "raytrace_test_scenes.hpp"
#include "sim/raytrace/ray_tracer.hpp"

namespace urbantoll::sim {
namespace {

using raytrace_test::BrutePath;
using raytrace_test::check_free;
using raytrace_test::kDeg;
using raytrace_test::validate;
using raytrace_test::Verdict;
using raytrace_test::Wall;
using raytrace_test::walls_of;

std::vector<map::Building> random_scene(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-55.0, 55.0), half(4.0, 14.0), ang(0.0, std::numbers::pi),
      height(5.0, 40.0), coin(0.0, 1.0);
  std::vector<map::Building> out;
  std::vector<std::pair<Eigen::Vector2d, double>> discs;
  while (out.size() < 12) {
    const Eigen::Vector2d c(pos(rng), pos(rng));
    const double hw = half(rng), hd = half(rng);
    const double r = std::hypot(hw, hd);
    bool clear = true;
    for (const auto& [c2, r2] : discs) clear = clear && (c - c2).norm() > r + r2 + 0.5;
    if (!clear) continue;
    discs.emplace_back(c, r);
    // Half axis-aligned (parallel families, as in real blocks), half at random angles.
    const double a = coin(rng) < 0.5 ? 0.0 : ang(rng);
    out.push_back(
        raytrace_test::rotated_box(c, hw, hd, a, height(rng), static_cast<std::int64_t>(out.size())));
  }
  return out;
}

struct RandomStats {
  int cases = 0, ambiguous = 0, reported = 0, missed = 0, valid = 0;
  std::array<int, 4> by_order{0, 0, 0, 0};
};

// complete: the tracer must report exactly the brute force's shortest kMaxPaths paths;
// otherwise only that every reported path is valid (and the misses are counted).
RandomStats run_random(const RayTracerOptions& options, bool complete) {
  RandomStats st;
  int& cases = st.cases;
  int& ambiguous = st.ambiguous;
  int& reported = st.reported;
  auto& by_order = st.by_order;
  std::mt19937 rng(20261214);
  std::uniform_real_distribution<double> pos(-60.0, 60.0), az(0.0, 2.0 * std::numbers::pi), el(3.0, 80.0);
  for (int scene = 0; scene < 8; ++scene) {
    const std::vector<map::Building> buildings = random_scene(rng);
    const RayTracer tracer(buildings, options);
    const std::vector<Wall> walls = walls_of(buildings);
    // The tracer's facade numbering must be the footprint edges in order.
    EXPECT_EQ(tracer.facade_count(), walls.size());
    if (tracer.facade_count() != walls.size()) return st;
    for (std::size_t i = 0; i < walls.size(); ++i) {
      EXPECT_LT((tracer.facade(i).a_en_m - walls[i].a).norm(), 1e-12);
      EXPECT_LT((tracer.facade(i).normal_en - walls[i].n).norm(), 1e-9);
    }
    const int nf = static_cast<int>(walls.size());
    for (int rxi = 0; rxi < 8; ++rxi) {
      Eigen::Vector3d rx;
      do {
        rx = Eigen::Vector3d(pos(rng), pos(rng), 1.5);
      } while (tracer.inside_building(rx.head<2>()));
      for (int si = 0; si < 10; ++si) {
        const Eigen::Vector3d to_sat = raytrace_test::sat_dir(az(rng), el(rng) * kDeg);
        const TraceResult r = tracer.trace(rx, to_sat);
        // Brute force: LOS, then every sequence of 1..3 facades.
        Verdict los;
        check_free(walls, rx.head<2>(), rx.z(), to_sat.head<2>().normalized(),
                   to_sat.z() / to_sat.head<2>().norm(), std::numeric_limits<double>::infinity(), los);
        bool amb = los.ambiguous;
        std::vector<BrutePath> valid;
        std::vector<int> seq;
        for (int a = 0; a < nf; ++a)
          for (int b = -1; b < nf; ++b)
            for (int c = -1; c < nf; ++c) {
              if (b < 0 && c >= 0) continue;
              seq = {a};
              if (b >= 0) seq.push_back(b);
              if (c >= 0) seq.push_back(c);
              if (b == a || (c >= 0 && c == b)) continue;
              // Necessary conditions first (the full check would reject these too): the
              // receiver is in front of its facade, the satellite lights the last one.
              if (walls[static_cast<std::size_t>(a)].n.dot(rx.head<2>() -
                                                           walls[static_cast<std::size_t>(a)].a) <= 0.0 ||
                  walls[static_cast<std::size_t>(seq.back())].n.dot(to_sat.head<2>()) <= 0.0)
                continue;
              double extra = 0.0;
              const Verdict v = validate(walls, seq, rx, to_sat, extra);
              if (v.failed) continue;
              if (v.ambiguous) {
                amb = true;
                continue;
              }
              valid.push_back({seq, extra});
            }
        ++cases;
        if (amb) {
          ++ambiguous;
          continue;
        }
        EXPECT_EQ(r.los, !los.failed);
        std::sort(valid.begin(), valid.end(),
                  [](const BrutePath& x, const BrutePath& y) { return x.extra < y.extra; });
        const std::size_t keep = std::min<std::size_t>(valid.size(), TraceResult::kMaxPaths);
        st.valid += static_cast<int>(keep);
        if (complete && static_cast<std::size_t>(r.n_paths) != keep) {
          for (const auto& bp : valid) {
            std::printf("brute:");
            for (int f : bp.seq)
              std::printf(" %d(n=%.9f,%.9f h=%g)", f, walls[f].n.x(), walls[f].n.y(), walls[f].h);
            std::printf(" extra %.6f\n", bp.extra);
          }
          for (int k = 0; k < r.n_paths; ++k)
            std::printf("tracer: %d %d %d extra %.6f\n", r.paths[k].facade[0], r.paths[k].facade[1],
                        r.paths[k].facade[2], r.paths[k].extra_m);
          std::printf("rx %.6f %.6f sat %.9f %.9f %.9f\n", rx.x(), rx.y(), to_sat.x(), to_sat.y(),
                      to_sat.z());
        }
        if (complete) {
          EXPECT_EQ(static_cast<std::size_t>(r.n_paths), keep)
              << "scene " << scene << " rx " << rxi << " sat " << si;
          if (static_cast<std::size_t>(r.n_paths) != keep) return st;
        }
        st.missed += static_cast<int>(keep) - std::min(r.n_paths, static_cast<int>(keep));
        for (std::size_t k = 0; k < static_cast<std::size_t>(r.n_paths); ++k) {
          const ReflectedPath& got = r.paths[k];
          std::vector<int> got_seq;
          for (int j = 0; j < got.reflections; ++j)
            got_seq.push_back(got.facade[static_cast<std::size_t>(j)]);
          // Each reported path validates on its own, with the same extra length.
          double extra = 0.0;
          const Verdict v = validate(walls, got_seq, rx, to_sat, extra);
          EXPECT_FALSE(v.failed || v.ambiguous) << "scene " << scene << " path " << k;
          EXPECT_NEAR(got.extra_m, extra, 1e-6);
          if (complete) {
            EXPECT_NEAR(got.extra_m, valid[k].extra, 1e-6);
          }
          EXPECT_GT(got.extra_m, 0.0);
          ++reported;
          ++by_order[got.reflections];
        }
      }
    }
  }
  return st;
}

TEST(RayTracerRandom, ExactOrientationsReportEveryValidPathAndNothingElse) {
  RayTracerOptions options;
  options.orientation_tolerance_rad = 1e-9;
  options.search = ReflectionSearch::Orientations;
  const RandomStats st = run_random(options, true);
  std::printf(
      "random exact: %d cases (%d ambiguous, skipped), %d paths checked (1/2/3 reflections: %d/%d/%d)\n",
      st.cases, st.ambiguous, st.reported, st.by_order[1], st.by_order[2], st.by_order[3]);
  EXPECT_LT(st.ambiguous, st.cases / 20);
  EXPECT_GT(st.by_order[1], 50);
  EXPECT_GT(st.by_order[2], 10);
  EXPECT_GT(st.by_order[3], 3);
}

TEST(RayTracerRandom, FacadeBeamsReportEveryValidPathAndNothingElse) {
  RayTracerOptions options;
  options.search = ReflectionSearch::FacadeBeams;
  const RandomStats st = run_random(options, true);
  std::printf(
      "random beams: %d cases (%d ambiguous, skipped), %d paths checked (1/2/3 reflections: %d/%d/%d)\n",
      st.cases, st.ambiguous, st.reported, st.by_order[1], st.by_order[2], st.by_order[3]);
  EXPECT_LT(st.ambiguous, st.cases / 20);
  EXPECT_GT(st.by_order[1], 50);
  EXPECT_GT(st.by_order[2], 10);
  EXPECT_GT(st.by_order[3], 3);
}

TEST(RayTracerRandom, MergedOrientationsReportOnlyValidPaths) {
  RayTracerOptions options;
  options.orientation_tolerance_rad = 10.0 * kDeg;  // much coarser than the default
  options.search = ReflectionSearch::Orientations;
  const RandomStats st = run_random(options, false);
  std::printf("random merged 10 deg: %d cases, %d of %d valid paths reported\n", st.cases, st.reported,
              st.valid);
  EXPECT_GT(st.reported, st.valid / 2);
  EXPECT_LE(st.reported, st.valid);
}

}  // namespace
}  // namespace urbantoll::sim
