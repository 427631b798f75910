// Road network topology helpers: segments_at_node from the segments' ends.
#include "tolling/map/topology.hpp"

#include <stdexcept>
#include <string>

namespace urbantoll::map {

void build_segments_at_node(CityMap& map) {
  map.segments_at_node.assign(map.nodes.size(), {});
  for (std::size_t i = 0; i < map.segments.size(); ++i) {
    const RoadSegment& s = map.segments[i];
    if (s.from_node >= map.nodes.size() || s.to_node >= map.nodes.size()) {
      throw std::out_of_range("segment " + s.id + " refers to a node that does not exist");
    }
    const auto index = static_cast<std::uint32_t>(i);
    map.segments_at_node[s.from_node].push_back(index);
    if (s.to_node != s.from_node) map.segments_at_node[s.to_node].push_back(index);
  }
}

}  // namespace urbantoll::map
