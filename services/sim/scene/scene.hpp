// Synthetic city scenes for the simulator: a parametric street canyon, a Manhattan grid and four
// sites modelled on the Urban Trench paper (Nantes, Paris XII, Grands Boulevards, Toulouse).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

/// What a synthetic scene knows of its streets beyond the map (the true street sections are made
/// from it, true_sections.hpp): one entry per road segment, in CityMap::segments order.
struct SceneStreets {
  std::vector<double> facade_width_m;  // the segment's street, facade to facade (centre line midway)
};

/// Builds the named scene (docs/sim-scenes.md):
///   canyon:W,H,L[,azimuth_deg[,block_m[,gap_m[,depth_m]]]]
///   grid[:NX[,NY[,block_m[,street_m[,H[,spread_m[,azimuth_deg]]]]]]]
///   nantes | paris-xii | grands-boulevards | toulouse
/// origin_override replaces the scene's default origin when not null. The same name and seed
/// always give the same map (bit for bit). Throws std::invalid_argument for an unknown name or
/// bad parameters, with a message listing the valid names. `streets`, when not null, receives the
/// scene's street data.
map::CityMap make_scene(const std::string& name, const gnss::Geodetic* origin_override, std::uint64_t seed,
                        SceneStreets* streets = nullptr);

/// The scene names and parameter forms accepted by make_scene (for help texts and errors).
std::vector<std::string> scene_names();

}  // namespace urbantoll::sim
