// The true Urban Trench street sections of a synthetic scene: per road segment W (the street's
// facade width), H left/right (the buildings whose facades face the segment, above the antenna) and
// P (where the traffic model drives), for sections.geojson (docs/sim-scenes.md).
#pragma once

#include "sim/scene/scene.hpp"
#include "sim/traffic/vehicle_motion.hpp"
#include "tolling/map/city_map.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::sim {

struct TrueSectionOptions {
  /// A segment is cut into several sections where, on one side, the facing buildings' heights would
  /// otherwise spread over more than this (two storeys) ...
  double split_height_m = 6.0;
  /// ... unless a piece shorter than this would result (at either end of the cut).
  double min_section_m = 10.0;
};

/// The sections of a scene made by make_scene (`streets` from the same call). Every segment gets
/// at least one section, in segment order, from -> to, together covering the segment:
///   W       = the street's facade-to-facade width (exact; the centre line lies midway);
///   H_left, H_right = the length-weighted mean height of the buildings with a facade edge on that
///             side's facade line (W/2 from the centre line) over the section, minus the antenna
///             height (traffic.antenna_height_m; 0 when lower); gaps between buildings and the
///             mouths of crossing streets are left out of the mean (the trench's walls are
///             continuous: an interruption is not a lower wall); 0 when no building faces that side;
///   H_sigma = the length-weighted RMS deviation of those heights from their side's mean;
///   P       = the mean lane centre of from -> to travel as VehicleMotion places it (right-hand
///             traffic: the lanes/2 right of the centre line of a two-way road, all lanes of a
///             one-way road), as a fraction of W from the left facade; P_sigma = the spread of the
///             lane centres (as if lanes were equally likely) and of the weave (amplitude uniform
///             in [0, traffic.lateral_wander_max_m]); P_min / P_max = the carriageway's edges;
///   azimuth = the segment's direction; origin truth; W_sigma = azimuth_sigma = 0.
/// Throws std::invalid_argument when `streets` does not match the map's segments.
trench::SectionSet true_sections(const map::CityMap& map, const SceneStreets& streets,
                                 const TrafficOptions& traffic = {}, const TrueSectionOptions& options = {});

}  // namespace urbantoll::sim
