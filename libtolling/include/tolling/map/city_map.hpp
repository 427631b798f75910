// The city as the simulator and the map matcher see it: road segments with stable ids and
// buildings as extruded footprints, in a local east-north-up frame around one geodetic origin.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"

namespace urbantoll::map {

/// Where a building's height came from (documented per source in docs/map-import.md).
enum class HeightSource { TagHeight, BuildingLevels, CityDefault, Scene };

/// An extruded building: footprint polygon (counter-clockwise, not closed, east/north metres in
/// the map's local frame) from the ground (up = 0 at the origin's height) to height_m.
struct Building {
  std::int64_t id = 0;  // OSM way/relation id, or a scene's own number
  std::vector<Eigen::Vector2d> footprint_en_m;
  double height_m = 0.0;
  HeightSource height_source = HeightSource::CityDefault;
};

/// A junction or shape point of the road network.
struct RoadNode {
  std::int64_t osm_id = 0;  // 0 for synthetic scenes
  Eigen::Vector2d en_m = Eigen::Vector2d::Zero();
};

/// One straight piece of a drivable way, between two consecutive nodes of that way.
/// id is "<osm_way_id>:<k>" (k-th segment of the way, from 0); synthetic scenes use their own
/// scheme ("canyon:0", "grid:h3:7"). Travel from -> to is always allowed, to -> from unless oneway.
struct RoadSegment {
  std::string id;
  std::int64_t way_id = 0;
  int index_in_way = 0;
  std::uint32_t from_node = 0, to_node = 0;  // indices into CityMap::nodes
  double length_m = 0.0;
  double width_m = 0.0;  // carriageway width (tag width, or lanes x lane width, or by class)
  int lanes = 1;
  bool oneway = false;
  std::string highway;  // OSM highway class ("primary", ...) or "scene"
  std::string name;
};

/// Roads and buildings of one city or scene in one local frame.
struct CityMap {
  gnss::Geodetic origin;  // ENU origin (radians, metres); local up = 0 at origin.height_m
  std::vector<RoadNode> nodes;
  std::vector<RoadSegment> segments;
  std::vector<Building> buildings;
  /// For each node, the segments touching it (either end), in ascending index order.
  std::vector<std::vector<std::uint32_t>> segments_at_node;
};

}  // namespace urbantoll::map
