#include "sim/raytrace/facades.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace urbantoll::sim::raytrace {

namespace {

double signed_area(const std::vector<Eigen::Vector2d>& poly) {
  double twice_area = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d& p = poly[i];
    const Eigen::Vector2d& q = poly[(i + 1) % poly.size()];
    twice_area += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * twice_area;
}

// Orientation of a normal's line, folded into [0, pi).
double line_angle_rad(const Eigen::Vector2d& n) {
  double angle = std::atan2(n.y(), n.x());
  if (angle < 0.0) angle += std::numbers::pi;
  if (angle >= std::numbers::pi) angle -= std::numbers::pi;
  return angle;
}

}  // namespace

std::vector<Facade> extract_facades(const std::vector<map::Building>& buildings) {
  constexpr double kMinEdgeM = 1e-3;
  std::vector<Facade> facades;
  for (std::size_t bi = 0; bi < buildings.size(); ++bi) {
    const auto& poly = buildings[bi].footprint_en_m;
    if (poly.size() < 3 || !(buildings[bi].height_m > 0.0)) continue;
    // Outward normal of edge e for a counter-clockwise polygon is e rotated by -90 degrees.
    const double orientation = signed_area(poly) >= 0.0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
      const Eigen::Vector2d& a = poly[i];
      const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
      const Eigen::Vector2d e = b - a;
      const double length_m = e.norm();
      if (length_m < kMinEdgeM) continue;
      Facade f;
      f.a = a;
      f.b = b;
      f.normal = orientation * Eigen::Vector2d(e.y(), -e.x()) / length_m;
      f.height_m = buildings[bi].height_m;
      f.building = static_cast<std::int32_t>(bi);
      facades.push_back(f);
    }
  }
  return facades;
}

OrientationClasses classify_orientations(std::vector<Facade>& facades, double tolerance_rad) {
  OrientationClasses classes;
  if (facades.empty()) return classes;
  std::vector<double> angle(facades.size());
  for (std::size_t i = 0; i < facades.size(); ++i) angle[i] = line_angle_rad(facades[i].normal);
  std::vector<std::size_t> order(facades.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t l, std::size_t r) { return angle[l] < angle[r]; });

  // Classes are at most tolerance_rad wide: a facade starts a new class when its angle is more
  // than the tolerance past the class's first angle. The last class joins the first when both
  // together, across the pi wrap-around, still fit in the tolerance.
  std::vector<std::int32_t> cls(facades.size(), -1);
  std::vector<double> first_angle{angle[order[0]]};
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double a = angle[order[k]];
    if (a - first_angle.back() > tolerance_rad) first_angle.push_back(a);
    cls[order[k]] = static_cast<std::int32_t>(first_angle.size() - 1);
  }
  const auto last = static_cast<std::int32_t>(first_angle.size() - 1);
  if (last > 0) {
    double first_class_end = angle[order[0]];
    for (std::size_t k = 0; k < order.size() && cls[order[k]] == 0; ++k) first_class_end = angle[order[k]];
    // The last class seen from the other side of the wrap-around starts at first_angle - pi.
    if (first_class_end - (first_angle.back() - std::numbers::pi) <= tolerance_rad)
      for (std::size_t i = 0; i < facades.size(); ++i)
        if (cls[i] == last) {
          cls[i] = 0;
          angle[i] -= std::numbers::pi;
        }
  }
  // Representative normal: the mean angle of the members.
  const auto n_classes = static_cast<std::size_t>(*std::max_element(cls.begin(), cls.end()) + 1);
  std::vector<double> sum(n_classes, 0.0);
  std::vector<int> count(n_classes, 0);
  for (std::size_t i = 0; i < facades.size(); ++i) {
    sum[static_cast<std::size_t>(cls[i])] += angle[i];
    ++count[static_cast<std::size_t>(cls[i])];
  }
  for (std::size_t c = 0; c < n_classes; ++c) {
    const double mean = count[c] > 0 ? sum[c] / count[c] : 0.0;
    classes.normal.emplace_back(std::cos(mean), std::sin(mean));
  }
  for (std::size_t i = 0; i < facades.size(); ++i) {
    facades[i].orientation = cls[i];
    const Eigen::Vector2d& n = classes.normal[static_cast<std::size_t>(cls[i])];
    facades[i].sign = facades[i].normal.dot(n) >= 0.0 ? 1.0 : -1.0;
    facades[i].exact_orientation = (facades[i].normal - facades[i].sign * n).norm() < 1e-12;
  }
  return classes;
}

double distance_to_segment(const Facade& f, const Eigen::Vector2d& p) {
  const Eigen::Vector2d e = f.b - f.a;
  const double t = std::clamp((p - f.a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  return (f.a + t * e - p).norm();
}

}  // namespace urbantoll::sim::raytrace
