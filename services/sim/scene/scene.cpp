// make_scene: splits "family:params", dispatches to the canyon, grid or paper-site builders.
#include "scene.hpp"

#include <stdexcept>

#include "scene_kinds.hpp"
#include "scene_params.hpp"

namespace urbantoll::sim {

std::vector<std::string> scene_names() {
  std::vector<std::string> names{"canyon:W,H,L[,azimuth_deg[,block_m[,gap_m[,depth_m]]]]",
                                 "grid[:NX[,NY[,block_m[,street_m[,H[,spread_m[,azimuth_deg]]]]]]]"};
  for (const auto& n : paper_site_names()) names.push_back(n);
  return names;
}

map::CityMap make_scene(const std::string& name, const gnss::Geodetic* origin_override, std::uint64_t seed,
                        SceneStreets* streets) {
  const std::size_t colon = name.find(':');
  const std::string family = name.substr(0, colon);
  const std::string params = colon == std::string::npos ? std::string{} : name.substr(colon + 1);
  if (family == "canyon")
    return make_canyon_scene(parse_scene_params(name, params, 7), origin_override, seed, streets);
  if (family == "grid")
    return make_grid_scene(parse_scene_params(name, params, 7), origin_override, seed, streets);
  if (colon == std::string::npos) {
    map::CityMap out;
    if (make_paper_site(name, origin_override, seed, out, streets)) return out;
  }
  scene_error(name, "unknown scene");
}

}  // namespace urbantoll::sim
