// Static facade-to-facade graph: for every facade, the facades a reflected ray leaving its front
// can reach on their front, within twice the reflection range (built once per scene).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sim/raytrace/facades.hpp"

namespace urbantoll::sim::raytrace {

struct FacadeGraph {
  std::vector<std::uint32_t> start;  // facades.size() + 1 offsets into next
  std::vector<std::int32_t> next;

  std::span<const std::int32_t> after(std::int32_t facade) const {
    const auto i = static_cast<std::size_t>(facade);
    return {next.data() + start[i], next.data() + start[i + 1]};
  }
};

/// Links F -> G (G != F) when part of G lies strictly in front of F's line, part of F strictly
/// in front of G's line, and the segments are at most max_span_m apart (two reflection points
/// within range of one receiver are at most twice the range apart). Conservative: every pair of
/// consecutive facades of a valid path is linked.
FacadeGraph build_facade_graph(const std::vector<Facade>& facades, double max_span_m);

}  // namespace urbantoll::sim::raytrace
