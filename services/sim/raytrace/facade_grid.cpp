#include "sim/raytrace/facade_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace urbantoll::sim::raytrace {

namespace {

struct Box {
  Eigen::Vector2d lo, hi;
};

// Appends item to every cell its box overlaps, in two passes (count, then fill).
template <class BoxOf>
void fill_rows(const FacadeGrid& g, std::size_t n_items, BoxOf box_of, std::vector<std::uint32_t>& start,
               std::vector<std::int32_t>& ids) {
  const std::size_t n_cells = static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny);
  start.assign(n_cells + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::uint32_t> cursor;
    if (pass == 1) {
      for (std::size_t c = 0; c < n_cells; ++c) start[c + 1] += start[c];
      ids.assign(start[n_cells], -1);
      cursor.assign(start.begin(), start.end() - 1);
    }
    for (std::size_t i = 0; i < n_items; ++i) {
      const Box b = box_of(i);
      const int x0 = g.cell_x(b.lo.x()), x1 = g.cell_x(b.hi.x());
      const int y0 = g.cell_y(b.lo.y()), y1 = g.cell_y(b.hi.y());
      for (int iy = y0; iy <= y1; ++iy)
        for (int ix = x0; ix <= x1; ++ix) {
          const auto c = static_cast<std::size_t>(g.cell_index(ix, iy));
          if (pass == 0)
            ++start[c + 1];
          else
            ids[cursor[c]++] = static_cast<std::int32_t>(i);
        }
    }
  }
}

}  // namespace

int FacadeGrid::cell_x(double e_m) const {
  const int ix = static_cast<int>(std::floor((e_m - min_en_m.x()) / cell_m));
  return std::clamp(ix, 0, nx - 1);
}

int FacadeGrid::cell_y(double n_m) const {
  const int iy = static_cast<int>(std::floor((n_m - min_en_m.y()) / cell_m));
  return std::clamp(iy, 0, ny - 1);
}

FacadeGrid build_facade_grid(const std::vector<Facade>& facades, const std::vector<map::Building>& buildings,
                             double cell_m) {
  if (!(cell_m > 0.0)) throw std::invalid_argument("ray tracer: grid_cell_m must be > 0");
  FacadeGrid g;
  g.cell_m = cell_m;
  if (facades.empty()) return g;
  Eigen::Vector2d lo = facades.front().a, hi = facades.front().a;
  for (const auto& f : facades) {
    lo = lo.cwiseMin(f.a).cwiseMin(f.b);
    hi = hi.cwiseMax(f.a).cwiseMax(f.b);
    g.max_height_m = std::max(g.max_height_m, f.height_m);
  }
  constexpr double kPadM = 1.0;
  lo.array() -= kPadM;
  hi.array() += kPadM;
  constexpr double kMaxCells = 16.0e6;
  const Eigen::Vector2d size = hi - lo;
  while ((size.x() / g.cell_m + 1.0) * (size.y() / g.cell_m + 1.0) > kMaxCells) g.cell_m *= 2.0;
  g.min_en_m = lo;
  g.nx = static_cast<int>(std::ceil(size.x() / g.cell_m));
  g.ny = static_cast<int>(std::ceil(size.y() / g.cell_m));

  fill_rows(
      g, facades.size(),
      [&](std::size_t i) {
        return Box{facades[i].a.cwiseMin(facades[i].b), facades[i].a.cwiseMax(facades[i].b)};
      },
      g.facade_start, g.facade_ids);
  g.cell_max_height_m.assign(static_cast<std::size_t>(g.nx) * static_cast<std::size_t>(g.ny), 0.0f);
  for (std::size_t c = 0; c + 1 < g.facade_start.size(); ++c)
    for (std::uint32_t k = g.facade_start[c]; k < g.facade_start[c + 1]; ++k)
      g.cell_max_height_m[c] = std::max(
          g.cell_max_height_m[c],
          // Rounded up so that float storage never hides a facade from the height skip.
          std::nextafter(static_cast<float>(facades[static_cast<std::size_t>(g.facade_ids[k])].height_m),
                         std::numeric_limits<float>::max()));

  fill_rows(
      g, buildings.size(),
      [&](std::size_t i) {
        const auto& poly = buildings[i].footprint_en_m;
        Box b{Eigen::Vector2d::Constant(1e300), Eigen::Vector2d::Constant(-1e300)};
        for (const auto& p : poly) {
          b.lo = b.lo.cwiseMin(p);
          b.hi = b.hi.cwiseMax(p);
        }
        if (poly.empty()) b.hi = b.lo = Eigen::Vector2d::Constant(-1e300);
        return b;
      },
      g.building_start, g.building_ids);
  return g;
}

}  // namespace urbantoll::sim::raytrace
