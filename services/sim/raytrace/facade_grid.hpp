// Uniform 2D acceleration grid over the scene: per cell, the facades and buildings whose
// bounding boxes overlap it (compressed rows) and the tallest facade, for DDA ray marching.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/raytrace/facades.hpp"

namespace urbantoll::sim::raytrace {

struct FacadeGrid {
  Eigen::Vector2d min_en_m = Eigen::Vector2d::Zero();  // south-west corner of cell (0, 0)
  double cell_m = 20.0;
  int nx = 0, ny = 0;                       // 0 when the scene has no facades
  double max_height_m = 0.0;                // tallest facade of the scene
  std::vector<std::uint32_t> facade_start;  // nx * ny + 1 offsets into facade_ids
  std::vector<std::int32_t> facade_ids;
  std::vector<float> cell_max_height_m;       // tallest facade listed in the cell
  std::vector<std::uint32_t> building_start;  // nx * ny + 1 offsets into building_ids
  std::vector<std::int32_t> building_ids;

  int cell_x(double e_m) const;  // clamped to [0, nx - 1]
  int cell_y(double n_m) const;  // clamped to [0, ny - 1]
  int cell_index(int ix, int iy) const { return iy * nx + ix; }
};

/// Builds the grid; cells are cell_m wide (enlarged if the scene would need more than ~16M cells).
FacadeGrid build_facade_grid(const std::vector<Facade>& facades, const std::vector<map::Building>& buildings,
                             double cell_m);

}  // namespace urbantoll::sim::raytrace
