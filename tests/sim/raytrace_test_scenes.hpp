// Scene helpers shared by the ray tracer tests: axis-aligned and rotated box buildings.
// Footprints are counter-clockwise, as map::Building requires.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::sim::raytrace_test {

inline map::Building box_building(double e0, double n0, double e1, double n1, double height_m,
                                  std::int64_t id = 0) {
  map::Building b;
  b.id = id;
  b.footprint_en_m = {{e0, n0}, {e1, n0}, {e1, n1}, {e0, n1}};
  b.height_m = height_m;
  b.height_source = map::HeightSource::Scene;
  return b;
}

inline map::Building rotated_box(const Eigen::Vector2d& centre, double half_w, double half_d,
                                 double angle_rad, double height_m, std::int64_t id = 0) {
  map::Building b;
  b.id = id;
  const Eigen::Vector2d ex(std::cos(angle_rad), std::sin(angle_rad));
  const Eigen::Vector2d ey(-ex.y(), ex.x());
  b.footprint_en_m = {centre - half_w * ex - half_d * ey, centre + half_w * ex - half_d * ey,
                      centre + half_w * ex + half_d * ey, centre - half_w * ex + half_d * ey};
  b.height_m = height_m;
  b.height_source = map::HeightSource::Scene;
  return b;
}

/// Unit receiver -> satellite vector from a math azimuth (counter-clockwise from east) and elevation.
inline Eigen::Vector3d sat_dir(double azimuth_rad, double elevation_rad) {
  return {std::cos(elevation_rad) * std::cos(azimuth_rad), std::cos(elevation_rad) * std::sin(azimuth_rad),
          std::sin(elevation_rad)};
}

}  // namespace urbantoll::sim::raytrace_test
