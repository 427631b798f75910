// The scene families behind make_scene: the parametric canyon, the Manhattan grid and the four
// paper sites, each built from its parsed parameters.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "sim/scene/scene.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

/// Origin used by canyon and grid scenes when none is given: Paris, Hôtel de Ville (48.8566 N,
/// 2.3522 E, 80 m ellipsoidal).
gnss::Geodetic default_scene_origin();

/// `streets` (may be null) receives the facade width of every segment's street.
map::CityMap make_canyon_scene(const std::vector<double>& params, const gnss::Geodetic* origin,
                               std::uint64_t seed, SceneStreets* streets);
map::CityMap make_grid_scene(const std::vector<double>& params, const gnss::Geodetic* origin,
                             std::uint64_t seed, SceneStreets* streets);
/// name is one of paper_site_names(); returns false when it is not.
bool make_paper_site(const std::string& name, const gnss::Geodetic* origin, std::uint64_t seed,
                     map::CityMap& out, SceneStreets* streets);
std::vector<std::string> paper_site_names();

}  // namespace urbantoll::sim
