// Occlusion by extruded buildings: marches an ascending ray (a horizontal direction and a slope)
// through the facade grid (Amanatides-Woo DDA) and returns the first wall it hits below the top.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/raytrace/facade_grid.hpp"
#include "sim/raytrace/facades.hpp"

namespace urbantoll::sim::raytrace {

/// A ray that rises tan_el metres per horizontal metre: point(s) = origin + s * dir,
/// up(s) = z0_m + s * tan_el, for horizontal distances s >= 0 (dir is a horizontal unit vector).
struct Ray2 {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();
  double z0_m = 0.0;
  double tan_el = 0.0;
};

struct Hit {
  std::int32_t facade = -1;  // -1: nothing hit
  double s_m = 0.0;          // horizontal distance from the ray origin
};

/// Horizontal distances closer than this to the ray origin are not hits (the ray's own facade).
inline constexpr double kSelfHitM = 1e-7;

/// The nearest facade crossed at kSelfHitM < s < s_max_m with up(s) < its height (a ray whose
/// height equals the top passes over). exclude (or -1) is never reported.
Hit first_hit(const FacadeGrid& grid, const std::vector<Facade>& facades, const Ray2& ray, double s_max_m,
              std::int32_t exclude);

}  // namespace urbantoll::sim::raytrace
