// The Urban Trench closed form (visibility_mask) against a brute-force image-free trace: a ray
// walked backwards from the antenna, reflected off whichever wall it meets below the wall's top.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>

#include "gnss/core/constants.hpp"
#include "gnss/urban_trench/visibility_mask.hpp"

namespace urbantoll::gnss {
namespace {

/// Brute force: every path of <= 3 specular wall reflections, traced in 3-D (street frame: x along
/// the street, y across from the left facade y = 0 to the right facade y = W, z up from the antenna).
struct TracedPath {
  bool valid = false;
  int reflections = 0;
  double extra_m = 0.0;
};

TracedPath trace(const StreetSection& s, double p, const Eigen::Vector3d& u, double initial_cross_sign) {
  Eigen::Vector3d pos(0.0, p * s.width_m, 0.0);
  const Eigen::Vector3d antenna = pos;
  Eigen::Vector3d dir(u.x(), initial_cross_sign * std::abs(u.y()), u.z());
  double length = 0.0;
  for (int bounces = 0; bounces <= kMaxTrenchReflections; ++bounces) {
    const bool to_right = dir.y() > 0.0;
    const double wall_y = to_right ? s.width_m : 0.0;
    const double wall_h = to_right ? s.height_right_m : s.height_left_m;
    const double lambda = (wall_y - pos.y()) / dir.y();
    const Eigen::Vector3d hit = pos + lambda * dir;
    if (hit.z() >= wall_h) {                            // leaves the street over this wall, in direction dir
      if ((dir.y() > 0.0) != (u.y() > 0.0)) return {};  // away from the satellite
      return {true, bounces, length - (pos - antenna).dot(u)};
    }
    length += lambda;  // |dir| = 1
    pos = hit;
    dir.y() = -dir.y();
  }
  return {};
}

struct BruteForce {
  SignalClass signal_class = SignalClass::Blocked;
  int reflections = 0;
  double extra_m = 0.0;
  bool multipath = false;
  double multipath_extra_m = 0.0;
};

BruteForce brute_force(const StreetSection& s, double p, double azimuth_rad, double elevation_rad) {
  const double beta = azimuth_rad - s.azimuth_rad;
  const Eigen::Vector3d u(std::cos(elevation_rad) * std::cos(beta), std::cos(elevation_rad) * std::sin(beta),
                          std::sin(elevation_rad));
  BruteForce out;
  const TracedPath a = trace(s, p, u, +1.0), b = trace(s, p, u, -1.0);
  TracedPath best, other;
  for (const TracedPath& t : {a, b}) {
    if (!t.valid) continue;
    if (!best.valid || t.reflections < best.reflections) {
      other = best;
      best = t;
    } else if (!other.valid || t.reflections < other.reflections) {
      other = t;
    }
  }
  if (!best.valid) return out;
  if (best.reflections == 0) {
    out.signal_class = SignalClass::Los;
    out.multipath = other.valid;
    out.multipath_extra_m = other.valid ? other.extra_m : 0.0;
  } else {
    out.signal_class = SignalClass::Nlos;
    out.reflections = best.reflections;
    out.extra_m = best.extra_m;
  }
  return out;
}

StreetSection section(double w, double hl, double hr, double azimuth_rad) {
  StreetSection s;
  s.width_m = w;
  s.height_left_m = hl;
  s.height_right_m = hr;
  s.azimuth_rad = azimuth_rad;
  return s;
}

TEST(UrbanTrenchVisibility, ClosedFormMatchesBruteForceTraceOn200kRandomCases) {
  std::mt19937_64 rng(20260417);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  long counts[5] = {0, 0, 0, 0, 0};  // LOS, NLOS 1, 2, 3, blocked
  long left = 0, right = 0, multipath = 0;
  for (int i = 0; i < 200000; ++i) {
    const double w = 4.0 + 56.0 * u01(rng);
    const double hl = 60.0 * u01(rng);
    const double hr = (i % 2 == 0) ? hl : 60.0 * u01(rng);  // half the cases: two different walls
    const StreetSection s = section(w, hl, hr, 2.0 * kPi * u01(rng));
    const double p = u01(rng);
    const double az = 2.0 * kPi * u01(rng);
    const double el = 0.5 * kPi * u01(rng);
    const SignalPrediction c = predict_signal(s, p, az, el);
    const BruteForce b = brute_force(s, p, az, el);
    ASSERT_EQ(c.signal_class, b.signal_class) << "case " << i;
    ASSERT_EQ(c.reflections, b.reflections) << "case " << i;
    ASSERT_NEAR(c.extra_m, b.extra_m, 1e-6) << "case " << i;
    ASSERT_EQ(c.multipath, b.multipath) << "case " << i;
    ASSERT_NEAR(c.multipath_extra_m, b.multipath_extra_m, 1e-6) << "case " << i;
    ++counts[c.signal_class == SignalClass::Los       ? 0
             : c.signal_class == SignalClass::Blocked ? 4
                                                      : c.reflections];
    (std::sin(az - s.azimuth_rad) < 0 ? left : right) += c.signal_class == SignalClass::Nlos;
    multipath += c.multipath;
  }
  // The draw exercises every class, on both sides.
  for (long n : counts) EXPECT_GT(n, 1000);
  EXPECT_GT(left, 10000);
  EXPECT_GT(right, 10000);
  EXPECT_GT(multipath, 10000);
}

/// The paper's closed form (equal walls, the satellite on the left, d = P, 2 - P, 2 + P) holds
/// where the image method's intermediate reflections stay on the walls.
TEST(UrbanTrenchVisibility, PaperCriticalElevationsAndExtraPaths) {
  const double w = 20.0, h = 20.0, p = 0.3;
  const StreetSection s = section(w, h, h, 0.0);  // street to the north; azimuth 270 deg = left
  const double az = 1.5 * kPi, sb = 1.0;          // |sin beta| = 1
  const double el1 = std::atan(h * sb / (p * w)), el2 = std::atan(h * sb / ((2 - p) * w)),
               el3 = std::atan(h * sb / ((2 + p) * w));
  EXPECT_NEAR(predict_signal(s, p, az, el1 + 1e-9).critical_elevation_rad, el1, 1e-12);
  EXPECT_EQ(predict_signal(s, p, az, el1 + 1e-6).signal_class, SignalClass::Los);
  const double e1 = 0.5 * (el1 + el2), e2 = 0.5 * (el2 + el3);
  const SignalPrediction one = predict_signal(s, p, az, e1), two = predict_signal(s, p, az, e2);
  EXPECT_EQ(one.reflections, 1);
  EXPECT_NEAR(one.extra_m, 2.0 * (1 - p) * w * std::cos(e1) * sb, 1e-9);
  EXPECT_EQ(two.reflections, 2);
  EXPECT_NEAR(two.extra_m, 2.0 * w * std::cos(e2) * sb, 1e-9);
  const double e3 = 0.5 * (el3 + std::atan(h * sb / ((4 - p) * w)));
  const SignalPrediction three = predict_signal(s, p, az, e3);
  EXPECT_EQ(three.reflections, 3);
  EXPECT_NEAR(three.extra_m, 2.0 * (2 - p) * w * std::cos(e3) * sb, 1e-9);
  // Mirrored: the satellite on the right sees d = 1 - P, 1 + P, 3 - P.
  const SignalPrediction r1 = predict_signal(s, p, 0.5 * kPi, std::atan(h / ((1.5 - p) * w)));
  EXPECT_EQ(r1.signal_class, SignalClass::Nlos);
  EXPECT_EQ(r1.reflections, 1);
}

/// Where the paper's thresholds are not the whole story: near the right wall, a satellite on the
/// left between el_3 and el_2 may have its second reflection point above the right wall's top.
TEST(UrbanTrenchVisibility, EscapingReflectionLeavesTheSatelliteBlocked) {
  const double w = 20.0, h = 20.0, p = 0.9;
  const StreetSection s = section(w, h, h, 0.0);
  // climb t with (2 - P) W t < H <= (1 + P) W t: t in [20/38, 20/22).
  const double t = 0.5 * (20.0 / 38.0 + 20.0 / 22.0);
  const SignalPrediction c = predict_signal(s, p, 1.5 * kPi, std::atan(t));
  EXPECT_EQ(c.signal_class, SignalClass::Blocked);
  const BruteForce b = brute_force(s, p, 1.5 * kPi, std::atan(t));
  EXPECT_EQ(b.signal_class, SignalClass::Blocked);
}

TEST(UrbanTrenchVisibility, OpenStreetsAndAlongTheStreetAreLos) {
  EXPECT_EQ(predict_signal(section(20, 0, 0, 0), 0.5, 1.0, 0.1).signal_class, SignalClass::Los);
  EXPECT_EQ(predict_signal(section(20, 30, 30, 0.3), 0.5, 0.3, 0.05).signal_class, SignalClass::Los);
  EXPECT_EQ(predict_signal(section(20, 30, 30, 0.3), 0.5, 0.3 + kPi, 0.05).signal_class, SignalClass::Los);
  // One open side: a satellite over it is in view, over the other wall it can't be reflected.
  const StreetSection one_side = section(20, 30, 0, 0);
  EXPECT_EQ(predict_signal(one_side, 0.5, 0.5 * kPi, 0.05).signal_class, SignalClass::Los);
  EXPECT_EQ(predict_signal(one_side, 0.5, 1.5 * kPi, 0.3).signal_class, SignalClass::Blocked);
}

}  // namespace
}  // namespace urbantoll::gnss
