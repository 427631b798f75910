// The Manhattan grid scene: NX x NY square blocks between straight streets of one width,
// perimeter rows of buildings with seeded heights (uniform H +- spread) and gaps.
#include <cmath>
#include <string>

#include "scene_kinds.hpp"
#include "scene_params.hpp"
#include "street_layout.hpp"

namespace urbantoll::sim {

map::CityMap make_grid_scene(const std::vector<double>& p, const gnss::Geodetic* origin, std::uint64_t seed,
                             SceneStreets* streets) {
  const std::string name = "grid";
  const double nx = p.size() > 0 ? p[0] : 4.0;
  const double ny = p.size() > 1 ? p[1] : 4.0;
  const double block_m = p.size() > 2 ? p[2] : 80.0;
  const double street_m = p.size() > 3 ? p[3] : 15.0;
  const double height_m = p.size() > 4 ? p[4] : 20.0;
  const double spread_m = p.size() > 5 ? p[5] : 5.0;
  const double azimuth_deg = p.size() > 6 ? p[6] : 90.0;
  for (double n : {nx, ny}) {
    if (n != std::floor(n) || n < 1.0 || n > 50.0)
      scene_error(name, "NX and NY must be whole numbers in [1, 50]");
  }
  if (!(block_m >= 10.0 && block_m <= 1000.0)) scene_error(name, "block_m must be in [10, 1000] m");
  if (!(street_m > 0.0 && street_m <= 100.0)) scene_error(name, "street_m must be in (0, 100] m");
  if (!(height_m > 0.0 && height_m <= 500.0)) scene_error(name, "H must be in (0, 500] m");
  if (!(spread_m >= 0.0 && spread_m < height_m)) scene_error(name, "spread_m must be in [0, H)");

  StreetLayout layout;
  layout.prefix = "grid";
  layout.x_axis_azimuth_deg = azimuth_deg;
  layout.margin_m = 0.5 * block_m;
  const double pitch = block_m + street_m;
  const int n_v = static_cast<int>(nx) + 1, n_h = static_cast<int>(ny) + 1;
  for (int i = 0; i < n_v; ++i) {
    layout.v_streets.push_back({(i - 0.5 * (n_v - 1)) * pitch, street_m, "grid v" + std::to_string(i)});
  }
  for (int j = 0; j < n_h; ++j) {
    layout.h_streets.push_back({(j - 0.5 * (n_h - 1)) * pitch, street_m, "grid h" + std::to_string(j)});
  }
  layout.style.depth_min_m = std::min(12.0, 0.25 * block_m);
  layout.style.depth_max_m = std::min(18.0, 0.35 * block_m);
  layout.style.height_min_m = height_m - spread_m;
  layout.style.height_max_m = height_m + spread_m;
  return build_street_layout(layout, origin != nullptr ? *origin : default_scene_origin(), seed, streets);
}

}  // namespace urbantoll::sim
