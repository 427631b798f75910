#include "sim/raytrace/ray_march.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace urbantoll::sim::raytrace {

namespace {

inline double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

}  // namespace

Hit first_hit(const FacadeGrid& grid, const std::vector<Facade>& facades, const Ray2& ray, double s_max_m,
              std::int32_t exclude) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Hit best;
  best.s_m = kInf;
  if (grid.nx == 0) return Hit{};
  // Beyond this distance the ray is above every building.
  if (ray.tan_el > 0.0) s_max_m = std::min(s_max_m, (grid.max_height_m - ray.z0_m) / ray.tan_el);
  if (!(s_max_m > kSelfHitM)) return Hit{};

  // Clip [0, s_max] to the grid's box (slab test).
  double t0 = 0.0, t1 = s_max_m;
  const double extent[2] = {grid.nx * grid.cell_m, grid.ny * grid.cell_m};
  const double o[2] = {ray.origin.x() - grid.min_en_m.x(), ray.origin.y() - grid.min_en_m.y()};
  const double d[2] = {ray.dir.x(), ray.dir.y()};
  for (int k = 0; k < 2; ++k) {
    if (std::abs(d[k]) < 1e-300) {
      if (o[k] < 0.0 || o[k] > extent[k]) return Hit{};
      continue;
    }
    double ta = (0.0 - o[k]) / d[k], tb = (extent[k] - o[k]) / d[k];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (t0 > t1) return Hit{};

  int cell[2] = {grid.cell_x(ray.origin.x() + t0 * d[0]), grid.cell_y(ray.origin.y() + t0 * d[1])};
  const int n_cells[2] = {grid.nx, grid.ny};
  int step[2];
  double t_next[2], t_delta[2];
  for (int k = 0; k < 2; ++k) {
    if (d[k] > 0.0) {
      step[k] = 1;
      t_next[k] = ((cell[k] + 1) * grid.cell_m - o[k]) / d[k];
      t_delta[k] = grid.cell_m / d[k];
    } else if (d[k] < 0.0) {
      step[k] = -1;
      t_next[k] = (cell[k] * grid.cell_m - o[k]) / d[k];
      t_delta[k] = -grid.cell_m / d[k];
    } else {
      step[k] = 0;
      t_next[k] = kInf;
      t_delta[k] = kInf;
    }
  }

  double s_enter = t0;
  for (;;) {
    const double s_exit = std::min({t_next[0], t_next[1], t1});
    const auto c = static_cast<std::size_t>(grid.cell_index(cell[0], cell[1]));
    if (ray.z0_m + s_enter * ray.tan_el < grid.cell_max_height_m[c]) {
      for (std::uint32_t k = grid.facade_start[c]; k < grid.facade_start[c + 1]; ++k) {
        const std::int32_t id = grid.facade_ids[k];
        if (id == exclude) continue;
        const Facade& f = facades[static_cast<std::size_t>(id)];
        const Eigen::Vector2d e = f.b - f.a;
        const double denom = cross2(ray.dir, e);
        if (std::abs(denom) < 1e-12) continue;  // parallel: grazing, never a crossing
        const Eigen::Vector2d q = f.a - ray.origin;
        const double s = cross2(q, e) / denom;
        if (!(s > kSelfHitM) || s >= s_max_m || s >= best.s_m) continue;
        const double t = cross2(q, ray.dir) / denom;
        if (t < 0.0 || t > 1.0) continue;
        if (ray.z0_m + s * ray.tan_el >= f.height_m) continue;  // passes over
        best.facade = id;
        best.s_m = s;
      }
      if (best.facade >= 0 && best.s_m <= s_exit) return best;
    }
    if (s_exit >= t1) break;
    // Step along the axis whose boundary comes first.
    const int axis = t_next[0] <= t_next[1] ? 0 : 1;
    cell[axis] += step[axis];
    if (cell[axis] < 0 || cell[axis] >= n_cells[axis]) break;
    s_enter = t_next[axis];
    t_next[axis] += t_delta[axis];
  }
  if (best.facade < 0) return Hit{};
  return best;
}

}  // namespace urbantoll::sim::raytrace
