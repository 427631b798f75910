// Orientation classes of facades: parallel facades (either way) share a class, classes are at
// most the tolerance wide, and the classes meet across the 0 / 180 degree wrap-around.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sim/raytrace/facades.hpp"

namespace urbantoll::sim::raytrace {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Facade> with_normals(std::initializer_list<double> angles_deg) {
  std::vector<Facade> out;
  for (double a : angles_deg) {
    Facade f;
    f.normal = {std::cos(a * kDeg), std::sin(a * kDeg)};
    out.push_back(f);
  }
  return out;
}

TEST(RayTracerOrientation, OppositeNormalsShareAClassWithOppositeSigns) {
  auto f = with_normals({90.0, -90.0, 0.0, 180.0});
  const OrientationClasses c = classify_orientations(f, 1e-9);
  ASSERT_EQ(c.normal.size(), 2u);
  EXPECT_EQ(f[0].orientation, f[1].orientation);
  EXPECT_EQ(f[2].orientation, f[3].orientation);
  EXPECT_NE(f[0].orientation, f[2].orientation);
  EXPECT_EQ(f[0].sign, -f[1].sign);
  EXPECT_EQ(f[2].sign, -f[3].sign);
  for (const auto& x : f) EXPECT_TRUE(x.exact_orientation);
}

TEST(RayTracerOrientation, ClassesAreAtMostTheToleranceWide) {
  // A chain of 0.4 degree steps: with a 1 degree tolerance no class may span more than 1 degree.
  auto f = with_normals({10.0, 10.4, 10.8, 11.2, 11.6, 12.0, 12.4});
  const OrientationClasses c = classify_orientations(f, 1.0 * kDeg);
  EXPECT_EQ(c.normal.size(), 3u);  // {10, 10.4, 10.8}, {11.2, 11.6, 12.0}, {12.4}
  EXPECT_EQ(f[0].orientation, f[2].orientation);
  EXPECT_NE(f[2].orientation, f[3].orientation);
  EXPECT_EQ(f[3].orientation, f[5].orientation);
  EXPECT_NE(f[5].orientation, f[6].orientation);
  // The representative is the mean: 10.4 degrees for the first class.
  const Eigen::Vector2d n = c.normal[static_cast<std::size_t>(f[0].orientation)];
  EXPECT_NEAR(std::atan2(n.y(), n.x()), 10.4 * kDeg, 1e-12);
  EXPECT_TRUE(f[1].exact_orientation);
  EXPECT_FALSE(f[0].exact_orientation);
}

TEST(RayTracerOrientation, WrapAroundJoinsClassesNearZeroAndPi) {
  auto f = with_normals({0.3, 179.6, 90.0});  // 179.6 is the line at -0.4 degrees
  const OrientationClasses c = classify_orientations(f, 1.0 * kDeg);
  EXPECT_EQ(c.normal.size(), 2u);
  EXPECT_EQ(f[0].orientation, f[1].orientation);
  EXPECT_EQ(f[0].sign, -f[1].sign);
  auto g = with_normals({0.3, 178.0});
  EXPECT_EQ(classify_orientations(g, 1.0 * kDeg).normal.size(), 2u);
}

}  // namespace
}  // namespace urbantoll::sim::raytrace
