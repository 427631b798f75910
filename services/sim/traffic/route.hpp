// Routes on the road network: a sequence of segments each driven in one direction, either drawn
// at random (no U-turn except at dead ends, one-way rules kept) or given as segment ids.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sim/signal/random.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

struct DirectedSegment {
  std::uint32_t segment = 0;  // index into CityMap::segments
  bool forward = true;        // driven from_node -> to_node
};

/// Node a directed segment starts / ends at.
std::uint32_t entry_node(const map::CityMap& m, DirectedSegment d);
std::uint32_t exit_node(const map::CityMap& m, DirectedSegment d);

/// A random route of at least min_length_m (shorter only when it runs into a one-way dead end):
/// the start is uniform over the network's length, each junction picks uniformly among the
/// segments allowed out of it other than the one just driven. Throws std::invalid_argument when
/// the map has no drivable segment.
std::vector<DirectedSegment> random_route(const map::CityMap& m, double min_length_m, Random& rng);

/// The route through the given segment ids, in order; each consecutive pair must share a node
/// and be drivable in the direction that implies. Throws std::invalid_argument naming the id.
std::vector<DirectedSegment> route_from_ids(const map::CityMap& m, std::span<const std::string> ids);

}  // namespace urbantoll::sim
