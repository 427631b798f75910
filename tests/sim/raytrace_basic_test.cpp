// Hand-computed ray tracer cases: one wall (critical elevation, one reflection), occlusion by a
// building behind or below the ray, reflection points off the facade or above it, occluded legs.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "raytrace_test_scenes.hpp"
#include "sim/raytrace/ray_tracer.hpp"

namespace urbantoll::sim {
namespace {

using raytrace_test::box_building;
using raytrace_test::sat_dir;

constexpr double kDeg = std::numbers::pi / 180.0;
const Eigen::Vector3d kRx(0.0, 0.0, 1.5);

// Index of the facade with the given outward normal on building b.
int facade_with_normal(const RayTracer& t, int building, const Eigen::Vector2d& n) {
  for (std::size_t i = 0; i < t.facade_count(); ++i)
    if (t.facade(i).building == building && (t.facade(i).normal_en - n).norm() < 1e-12)
      return static_cast<int>(i);
  return -1;
}

TEST(RayTracerWall, FacadesOfABox) {
  const RayTracer t({box_building(-50, 10, 50, 20, 30)});
  ASSERT_EQ(t.facade_count(), 4u);
  EXPECT_GE(facade_with_normal(t, 0, {0, -1}), 0);
  EXPECT_GE(facade_with_normal(t, 0, {0, 1}), 0);
  EXPECT_GE(facade_with_normal(t, 0, {1, 0}), 0);
  EXPECT_GE(facade_with_normal(t, 0, {-1, 0}), 0);
  EXPECT_TRUE(t.inside_building({0, 15}));
  EXPECT_FALSE(t.inside_building({0, 5}));
  EXPECT_FALSE(t.inside_building({60, 15}));
}

TEST(RayTracerWall, ClockwiseFootprintStillHasOutwardNormals) {
  auto b = box_building(-50, 10, 50, 20, 30);
  std::reverse(b.footprint_en_m.begin(), b.footprint_en_m.end());
  const RayTracer t({b});
  EXPECT_GE(facade_with_normal(t, 0, {0, -1}), 0);
  EXPECT_GE(facade_with_normal(t, 0, {0, 1}), 0);
}

// Wall 10 m north of the receiver, 30 m high: the direct ray to a northern satellite clears it iff
// 1.5 + 10 tan(el) >= 30, i.e. el >= atan(2.85).
TEST(RayTracerWall, CriticalElevation) {
  const RayTracer t({box_building(-50, 10, 50, 20, 30)});
  const double el_c = std::atan((30.0 - 1.5) / 10.0);
  for (double az : {90.0 * kDeg, 60.0 * kDeg, 120.0 * kDeg}) {
    // Along az the wall is 10 / sin(az) away horizontally.
    const double el = std::atan((30.0 - 1.5) * std::sin(az) / 10.0);
    EXPECT_TRUE(t.trace(kRx, sat_dir(az, el + 1e-7)).los) << az;
    EXPECT_FALSE(t.trace(kRx, sat_dir(az, el - 1e-7)).los) << az;
  }
  EXPECT_TRUE(t.trace(kRx, sat_dir(90 * kDeg, el_c + 1e-7)).los);
  // Satellites to the south see nothing in the way; below the horizon is never visible.
  EXPECT_TRUE(t.trace(kRx, sat_dir(-90 * kDeg, 5 * kDeg)).los);
  EXPECT_FALSE(t.trace(kRx, sat_dir(-90 * kDeg, -1 * kDeg)).los);
}

TEST(RayTracerWall, BlockedBehindAndClearOverLowBuilding) {
  // Receiver between a low building (south, 5 m) and a tall one (north, 40 m), both 10 m away.
  const RayTracer t({box_building(-50, 10, 50, 20, 40), box_building(-50, -20, 50, -10, 5)});
  // North at 30 deg: at 10 m the ray is at 1.5 + 5.77 = 7.27 m < 40: blocked.
  EXPECT_FALSE(t.trace(kRx, sat_dir(90 * kDeg, 30 * kDeg)).los);
  // South at 30 deg: 7.27 m > 5 m: passes over the low building.
  EXPECT_TRUE(t.trace(kRx, sat_dir(-90 * kDeg, 30 * kDeg)).los);
  // South at 15 deg: 1.5 + 10 tan 15 = 4.18 m < 5: blocked.
  EXPECT_FALSE(t.trace(kRx, sat_dir(-90 * kDeg, 15 * kDeg)).los);
}

// A satellite to the south-east (azimuth -60 deg, elevation 20 deg) lights the wall's south facade
// (normal -north, cos(angle to the normal) = sin 60). The receiver's image is 20 m south of it, so
// the extra path is 2 * 10 * cos(20) * sin(60). The reflection point is where the mirrored ray
// (cos 60, sin 60) meets north = 10: east = 10 / tan 60 = 5.774, up = 1.5 + (10 / sin 60) tan 20 = 5.70.
struct OneReflection {
  static constexpr double az = -60.0 * kDeg;
  static constexpr double el = 20.0 * kDeg;
  static double extra() { return 2.0 * 10.0 * std::cos(el) * std::sin(60.0 * kDeg); }
};

TEST(RayTracerWall, SingleReflectionExtraPath) {
  const RayTracer t({box_building(-50, 10, 50, 20, 30)});
  const TraceResult r = t.trace(kRx, sat_dir(OneReflection::az, OneReflection::el));
  EXPECT_TRUE(r.los);
  ASSERT_EQ(r.n_paths, 1);
  EXPECT_EQ(r.paths[0].reflections, 1);
  EXPECT_EQ(r.paths[0].facade[0], facade_with_normal(t, 0, {0, -1}));
  EXPECT_EQ(r.paths[0].facade[1], -1);
  EXPECT_NEAR(r.paths[0].extra_m, OneReflection::extra(), 1e-9);
  EXPECT_NEAR(r.paths[0].extra_m, 16.2760, 1e-4);  // 20 * 0.93969 * 0.86603
}

TEST(RayTracerWall, ReflectionPointMustLieOnTheFacade) {
  const Eigen::Vector3d sat = sat_dir(OneReflection::az, OneReflection::el);
  EXPECT_EQ(RayTracer({box_building(-5.7, 10, 5.7, 20, 30)}).trace(kRx, sat).n_paths, 0);  // point at 5.774
  EXPECT_EQ(RayTracer({box_building(-5.8, 10, 5.8, 20, 30)}).trace(kRx, sat).n_paths, 1);
  EXPECT_EQ(RayTracer({box_building(5.8, 10, 20, 20, 30)}).trace(kRx, sat).n_paths, 0);
}

TEST(RayTracerWall, ReflectionPointMustBeBelowTheTop) {
  const Eigen::Vector3d sat = sat_dir(OneReflection::az, OneReflection::el);
  const double up_m = 1.5 + 10.0 / std::sin(60.0 * kDeg) * std::tan(OneReflection::el);  // 5.703
  EXPECT_EQ(RayTracer({box_building(-50, 10, 50, 20, up_m - 1e-6)}).trace(kRx, sat).n_paths, 0);
  EXPECT_EQ(RayTracer({box_building(-50, 10, 50, 20, up_m + 1e-6)}).trace(kRx, sat).n_paths, 1);
}

TEST(RayTracerWall, FacadeBackToTheSatelliteDoesNotReflect) {
  // Satellite to the north-east: the south facade is in its shadow, no reflection on it.
  const RayTracer t({box_building(-50, 10, 50, 20, 30)});
  const TraceResult r = t.trace(kRx, sat_dir(60 * kDeg, 20 * kDeg));
  EXPECT_FALSE(r.los);
  EXPECT_EQ(r.n_paths, 0);
}

TEST(RayTracerWall, OccludedReceiverLegIsRejected) {
  // A 40 m pillar across the receiver -> reflection point leg (which passes east 2.887 at north 5).
  const RayTracer t({box_building(-50, 10, 50, 20, 30), box_building(2.5, 4.5, 3.5, 5.5, 40)});
  const int wall = facade_with_normal(t, 0, {0, -1});
  const TraceResult r = t.trace(kRx, sat_dir(OneReflection::az, OneReflection::el));
  EXPECT_TRUE(r.los);
  for (int k = 0; k < r.n_paths; ++k)
    for (int f : r.paths[static_cast<std::size_t>(k)].facade) EXPECT_NE(f, wall);
}

TEST(RayTracerWall, OccludedSkyLegIsRejected) {
  // The leg from the reflection point (5.774, 10) towards the satellite crosses north = 1 at east
  // 10.97, 9.5 m up: a 50 m building there blocks it but not the direct ray (east 0.58 at north -1).
  // One bounce only: with three, wall -> the building's north facade -> wall is a valid path.
  const Eigen::Vector3d sat = sat_dir(OneReflection::az, OneReflection::el);
  RayTracerOptions one;
  one.max_bounces = 1;
  const RayTracer t({box_building(-50, 10, 50, 20, 30), box_building(10, -1, 14, 1, 50)}, one);
  const TraceResult r = t.trace(kRx, sat);
  EXPECT_TRUE(r.los);
  EXPECT_EQ(r.n_paths, 0);
  // Only 9 m high, the leg passes over it.
  const RayTracer low({box_building(-50, 10, 50, 20, 30), box_building(10, -1, 14, 1, 9)}, one);
  EXPECT_EQ(low.trace(kRx, sat).n_paths, 1);
}

TEST(RayTracerWall, FarFacadesAreIgnored) {
  RayTracerOptions o;
  o.max_reflection_distance_m = 11.0;  // the reflection point is 11.55 m away
  const Eigen::Vector3d sat = sat_dir(OneReflection::az, OneReflection::el);
  EXPECT_EQ(RayTracer({box_building(-50, 10, 50, 20, 30)}, o).trace(kRx, sat).n_paths, 0);
  o.max_reflection_distance_m = 12.0;
  EXPECT_EQ(RayTracer({box_building(-50, 10, 50, 20, 30)}, o).trace(kRx, sat).n_paths, 1);
  o.max_bounces = 0;
  EXPECT_EQ(RayTracer({box_building(-50, 10, 50, 20, 30)}, o).trace(kRx, sat).n_paths, 0);
}

TEST(RayTracerWall, TraceAllMatchesTrace) {
  const RayTracer t({box_building(-50, 10, 50, 20, 30), box_building(-50, -30, 50, -12, 25)});
  std::vector<Eigen::Vector3d> sats;
  for (int k = 0; k < 12; ++k) sats.push_back(sat_dir(k * 30.0 * kDeg + 0.1, (10.0 + 6.0 * k) * kDeg));
  std::vector<TraceResult> all(sats.size());
  t.trace_all(kRx, sats, all);
  int with_paths = 0;
  for (std::size_t i = 0; i < sats.size(); ++i) {
    const TraceResult one = t.trace(kRx, sats[i]);
    EXPECT_EQ(one.los, all[i].los);
    ASSERT_EQ(one.n_paths, all[i].n_paths);
    for (int k = 0; k < one.n_paths; ++k) {
      EXPECT_EQ(one.paths[static_cast<std::size_t>(k)].facade,
                all[i].paths[static_cast<std::size_t>(k)].facade);
      EXPECT_EQ(one.paths[static_cast<std::size_t>(k)].extra_m,
                all[i].paths[static_cast<std::size_t>(k)].extra_m);
    }
    with_paths += one.n_paths > 0;
  }
  EXPECT_GT(with_paths, 3);
}

TEST(RayTracerWall, ConcurrentTracesAgreeWithSerial) {
  std::vector<map::Building> city;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      city.push_back(box_building(i * 40.0, j * 40.0, i * 40.0 + 28.0, j * 40.0 + 30.0,
                                  12.0 + 7.0 * ((i * 5 + j * 3) % 7)));
  const RayTracer t(city);
  std::vector<Eigen::Vector3d> sats;
  for (int k = 0; k < 15; ++k) sats.push_back(sat_dir(k * 0.41 + 0.05, (8.0 + 5.0 * k) * kDeg));
  std::vector<Eigen::Vector3d> rxs;
  for (int k = 0; k < 40; ++k) rxs.emplace_back(34.0 + (k % 5) * 40.0, 5.0 + k * 5.1, 1.5);
  std::vector<TraceResult> serial(rxs.size() * sats.size());
  for (std::size_t r = 0; r < rxs.size(); ++r)
    t.trace_all(rxs[r], sats, std::span(serial).subspan(r * sats.size(), sats.size()));
  std::vector<std::vector<TraceResult>> parallel(4, std::vector<TraceResult>(serial.size()));
  std::vector<std::thread> threads;
  for (auto& p : parallel)
    threads.emplace_back([&] {
      for (int rep = 0; rep < 20; ++rep)
        for (std::size_t r = 0; r < rxs.size(); ++r)
          t.trace_all(rxs[r], sats, std::span(p).subspan(r * sats.size(), sats.size()));
    });
  for (auto& th : threads) th.join();
  int paths = 0;
  for (const auto& p : parallel)
    for (std::size_t i = 0; i < serial.size(); ++i) {
      EXPECT_EQ(p[i].los, serial[i].los);
      ASSERT_EQ(p[i].n_paths, serial[i].n_paths);
      for (int k = 0; k < serial[i].n_paths; ++k)
        EXPECT_EQ(p[i].paths[static_cast<std::size_t>(k)].facade,
                  serial[i].paths[static_cast<std::size_t>(k)].facade);
      paths += serial[i].n_paths;
    }
  EXPECT_GT(paths, 100);
}

TEST(RayTracerWall, EmptySceneSeesEverything) {
  const RayTracer t(std::vector<map::Building>{});
  const TraceResult r = t.trace(kRx, sat_dir(1.0, 0.1));
  EXPECT_TRUE(r.los);
  EXPECT_EQ(r.n_paths, 0);
  EXPECT_FALSE(t.inside_building({0, 0}));
}

}  // namespace
}  // namespace urbantoll::sim
