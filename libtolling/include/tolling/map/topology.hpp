// Road network topology helpers shared by the OSM import and the synthetic scenes:
// segments_at_node from the segments' ends.
#pragma once

#include "tolling/map/city_map.hpp"

namespace urbantoll::map {

/// Fills map.segments_at_node (one list per node, segment indices ascending).
/// Throws std::out_of_range if a segment refers to a node that does not exist.
void build_segments_at_node(CityMap& map);

}  // namespace urbantoll::map
