// Facades of extruded buildings: every footprint edge becomes a vertical wall segment with its
// outward normal, its height and an orientation class (facades on parallel lines share a class).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::sim::raytrace {

/// One vertical wall: segment a -> b (east/north metres) from up = 0 to height_m.
struct Facade {
  Eigen::Vector2d a = Eigen::Vector2d::Zero();
  Eigen::Vector2d b = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal = Eigen::Vector2d::Zero();  // unit, pointing out of the building
  double height_m = 0.0;
  std::int32_t building = -1;     // index into the building list
  std::int32_t orientation = -1;  // orientation class (see OrientationClasses)
  double sign = 1.0;              // normal ~ sign * class normal
  bool exact_orientation = true;  // normal == sign * class normal (to 1e-12)
};

/// The distinct wall orientations of a scene: facades whose normals are parallel (either way)
/// within the tolerance share a class and therefore the same mirror matrix.
struct OrientationClasses {
  std::vector<Eigen::Vector2d> normal;  // canonical unit normal per class (angle in [0, pi))
};

/// Facades of all buildings, in building order then footprint edge order (edge i joins vertex i
/// to vertex i + 1). Footprints given clockwise are accepted (normals still point outwards);
/// degenerate edges (shorter than 1 mm) are skipped.
std::vector<Facade> extract_facades(const std::vector<map::Building>& buildings);

/// Groups the facades into orientation classes and fills Facade::orientation and sign.
OrientationClasses classify_orientations(std::vector<Facade>& facades, double tolerance_rad);

/// Horizontal distance from a point to a facade's segment.
double distance_to_segment(const Facade& f, const Eigen::Vector2d& p);

}  // namespace urbantoll::sim::raytrace
