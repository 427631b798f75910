// Independent brute force for the ray tracer tests: walls straight from the footprints, images,
// reflection points, front faces, specular law, heights, range, every leg against every wall.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::sim::raytrace_test {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline constexpr double kEps = 1e-6;  // closer calls than this make a case ambiguous (skipped)
inline constexpr double kRangeM = 200.0;

inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

// Three-valued check: a condition "x > 0" passes, fails, or is too close to call.
struct Verdict {
  bool failed = false, ambiguous = false;
  void need_positive(double x) {
    if (x < -kEps)
      failed = true;
    else if (x <= kEps)
      ambiguous = true;
  }
};

// One wall taken straight from a footprint (not from the tracer).
struct Wall {
  Eigen::Vector2d a, b, n;
  double h;
};

inline std::vector<Wall> walls_of(const std::vector<map::Building>& buildings) {
  std::vector<Wall> walls;
  for (const auto& bld : buildings) {
    const auto& p = bld.footprint_en_m;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const Eigen::Vector2d a = p[i], b = p[(i + 1) % p.size()];
      const Eigen::Vector2d e = (b - a).normalized();
      walls.push_back({a, b, Eigen::Vector2d(e.y(), -e.x()), bld.height_m});  // CCW: outward is right
    }
  }
  return walls;
}

// Is the ascending segment from p (at up z) along unit d, horizontal length len (may be inf), free?
inline void check_free(const std::vector<Wall>& walls, const Eigen::Vector2d& p, double z,
                       const Eigen::Vector2d& d, double tan_el, double len, Verdict& v) {
  for (const Wall& w : walls) {
    const Eigen::Vector2d e = w.b - w.a;
    const double den = cross(d, e);
    if (std::abs(den) < 1e-12) continue;
    const double s = cross(w.a - p, e) / den, t = cross(w.a - p, d) / den;
    const double len_e = e.norm();
    // A crossing inside the leg, inside the wall, below its top blocks. Each strict inequality is
    // scored; the crossing is decisive only if all three are clear.
    Verdict cross_v;
    cross_v.need_positive(s - 10.0 * kEps);
    if (std::isfinite(len)) cross_v.need_positive(len - s - 10.0 * kEps);
    cross_v.need_positive(t * len_e);
    cross_v.need_positive((1.0 - t) * len_e);
    cross_v.need_positive(w.h - (z + s * tan_el));
    if (cross_v.failed) continue;  // clearly not a blocking crossing
    if (cross_v.ambiguous)
      v.ambiguous = true;
    else
      v.failed = true;  // blocked
  }
}

struct BrutePath {
  std::vector<int> seq;
  double extra = 0.0;
};

// Validates a facade sequence (receiver side first) for a plane wave along to_sat; returns the
// 3D path length difference against the direct path via a far wavefront.
inline Verdict validate(const std::vector<Wall>& walls, const std::vector<int>& seq,
                        const Eigen::Vector3d& rx, const Eigen::Vector3d& to_sat, double& extra) {
  Verdict v;
  const Eigen::Vector2d u = to_sat.head<2>().normalized();
  const double tan_el = to_sat.z() / to_sat.head<2>().norm();
  const std::size_t k = seq.size();
  // Images of the receiver: I0 = rx, I(j+1) = mirror of Ij in the line of wall j.
  std::vector<Eigen::Vector2d> img{rx.head<2>()};
  for (int f : seq) {
    const Wall& w = walls[static_cast<std::size_t>(f)];
    const Eigen::Vector2d& q = img.back();
    img.push_back(q - 2.0 * (q - w.a).dot(w.n) * w.n);
  }
  // Reflection points from the sky side: the last lies on the line from the last image along u,
  // each earlier one on the line from the later point to the previous image.
  std::vector<Eigen::Vector2d> pt(k);
  Eigen::Vector2d from = img[k], dir = u;
  for (std::size_t j = k; j-- > 0;) {
    const Wall& w = walls[static_cast<std::size_t>(seq[j])];
    const Eigen::Vector2d e = w.b - w.a;
    const double den = cross(dir, e);
    if (std::abs(den) < 1e-12) {
      v.failed = true;
      return v;
    }
    const double s = cross(w.a - from, e) / den, t = cross(w.a - from, dir) / den;
    if (j == k - 1) v.need_positive(s);  // the wall lies between the last image and the sky
    v.need_positive(t * e.norm());
    v.need_positive((1.0 - t) * e.norm());
    pt[j] = from + s * dir;
    from = pt[j];
    dir = (img[j] - pt[j]).normalized();
  }
  // Walk the polyline from the receiver: facing, heights, range, free legs.
  Eigen::Vector2d p = rx.head<2>();
  double travelled = 0.0;
  std::vector<Eigen::Vector3d> poly{rx};
  for (std::size_t j = 0; j < k; ++j) {
    const Wall& w = walls[static_cast<std::size_t>(seq[j])];
    const Eigen::Vector2d leg = pt[j] - p;
    const double len = leg.norm();
    v.need_positive(len);
    if (v.failed) return v;
    const Eigen::Vector2d d = leg / len;
    v.need_positive(-d.dot(w.n));  // arrives on the front
    check_free(walls, p, rx.z() + travelled * tan_el, d, tan_el, len, v);
    travelled += len;
    const double z = rx.z() + travelled * tan_el;
    v.need_positive(w.h - z);
    v.need_positive(kRangeM - (pt[j] - rx.head<2>()).norm());
    poly.emplace_back(pt[j].x(), pt[j].y(), z);
    p = pt[j];
  }
  v.need_positive(u.dot(walls[static_cast<std::size_t>(seq[k - 1])].n));  // leaves the front
  // Specular law at every reflection point: the leaving leg mirrors the arriving one.
  for (std::size_t j = 0; j < k; ++j) {
    const Eigen::Vector2d n = walls[static_cast<std::size_t>(seq[j])].n;
    const Eigen::Vector2d in = (pt[j] - (j == 0 ? Eigen::Vector2d(rx.head<2>()) : pt[j - 1])).normalized();
    const Eigen::Vector2d out = j + 1 < k ? Eigen::Vector2d((pt[j + 1] - pt[j]).normalized()) : u;
    v.need_positive(1e-3 - (in - 2.0 * in.dot(n) * n - out).norm());
  }
  check_free(walls, p, rx.z() + travelled * tan_el, u, tan_el, std::numeric_limits<double>::infinity(), v);
  // Path length: the polyline plus the leg from the wavefront plane through the origin's far side.
  double legs = 0.0;
  for (std::size_t j = 1; j < poly.size(); ++j) legs += (poly[j] - poly[j - 1]).norm();
  // The consistency of the polyline: each leg must rise at tan_el (the image construction).
  extra = legs - (poly.back() - rx).dot(to_sat);
  return v;
}

}  // namespace urbantoll::sim::raytrace_test
