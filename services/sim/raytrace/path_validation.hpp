// Exact image-method check of one facade sequence for a plane wave: reflection points from the
// receiver's images, each on its facade and below its top, every leg free, the last to the sky.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "sim/raytrace/facade_grid.hpp"
#include "sim/raytrace/facades.hpp"

namespace urbantoll::sim::raytrace {

struct PathQuery {
  Eigen::Vector2d rx_en_m = Eigen::Vector2d::Zero();
  double rx_up_m = 0.0;
  Eigen::Vector2d u_h = Eigen::Vector2d::UnitX();  // horizontal unit direction to the satellite
  double tan_el = 0.0;
  double cos_el = 1.0;
  double max_reflection_distance_m = 200.0;
};

/// True when the sequence (receiver side first, 1..3 facades) is a valid specular path; then
/// extra_m is its length minus the direct path's.
bool validate_path(const FacadeGrid& grid, const std::vector<Facade>& facades, const PathQuery& q,
                   std::span<const std::int32_t> sequence, double& extra_m);

}  // namespace urbantoll::sim::raytrace
