#include "sim/traffic/route.hpp"

#include <stdexcept>
#include <unordered_map>

namespace urbantoll::sim {

std::uint32_t entry_node(const map::CityMap& m, DirectedSegment d) {
  const auto& s = m.segments[d.segment];
  return d.forward ? s.from_node : s.to_node;
}

std::uint32_t exit_node(const map::CityMap& m, DirectedSegment d) {
  const auto& s = m.segments[d.segment];
  return d.forward ? s.to_node : s.from_node;
}

namespace {

bool drivable(const map::RoadSegment& s) { return s.length_m > 0.0; }

/// Segments one may drive next out of node, other than `came_from`.
void exits(const map::CityMap& m, std::uint32_t node, std::uint32_t came_from,
           std::vector<DirectedSegment>& out) {
  out.clear();
  if (node >= m.segments_at_node.size()) return;
  for (const std::uint32_t i : m.segments_at_node[node]) {
    if (i == came_from) continue;
    const auto& s = m.segments[i];
    if (!drivable(s)) continue;
    if (s.from_node == node)
      out.push_back({i, true});
    else if (s.to_node == node && !s.oneway)
      out.push_back({i, false});
  }
}

}  // namespace

std::vector<DirectedSegment> random_route(const map::CityMap& m, double min_length_m, Random& rng) {
  double total = 0.0;
  for (const auto& s : m.segments)
    if (drivable(s)) total += s.length_m;
  if (!(total > 0.0)) throw std::invalid_argument("the road network has no drivable segment");
  // Start: a point uniform over the network's length.
  double pick = rng.uniform() * total;
  std::uint32_t start = 0;
  for (std::uint32_t i = 0; i < m.segments.size(); ++i) {
    if (!drivable(m.segments[i])) continue;
    start = i;
    if (pick < m.segments[i].length_m) break;
    pick -= m.segments[i].length_m;
  }
  const bool forward = m.segments[start].oneway || rng.uniform() < 0.5;
  std::vector<DirectedSegment> route{{start, forward}};
  double length = m.segments[start].length_m;
  std::vector<DirectedSegment> next;
  // Bounded: a route never needs more segments than this to reach the length (guards cycles of
  // zero progress on degenerate maps).
  const std::size_t max_segments = 100000;
  while (length < min_length_m && route.size() < max_segments) {
    const DirectedSegment cur = route.back();
    exits(m, exit_node(m, cur), cur.segment, next);
    if (next.empty()) {
      const auto& s = m.segments[cur.segment];
      if (s.oneway) break;                          // one-way dead end: the route ends here
      next.push_back({cur.segment, !cur.forward});  // U-turn at a dead end
    }
    const DirectedSegment d = next[static_cast<std::size_t>(rng.below(next.size()))];
    route.push_back(d);
    length += m.segments[d.segment].length_m;
  }
  return route;
}

std::vector<DirectedSegment> route_from_ids(const map::CityMap& m, std::span<const std::string> ids) {
  if (ids.empty()) throw std::invalid_argument("empty route");
  std::unordered_map<std::string, std::uint32_t> by_id;
  for (std::uint32_t i = 0; i < m.segments.size(); ++i) by_id.emplace(m.segments[i].id, i);
  std::vector<std::uint32_t> idx;
  for (const auto& id : ids) {
    const auto it = by_id.find(id);
    if (it == by_id.end()) throw std::invalid_argument("route: unknown segment id '" + id + "'");
    idx.push_back(it->second);
  }
  std::vector<DirectedSegment> route;
  for (std::size_t k = 0; k < idx.size(); ++k) {
    const auto& s = m.segments[idx[k]];
    bool forward = true;
    if (k + 1 < idx.size()) {
      const auto& n = m.segments[idx[k + 1]];
      const bool to_joins = s.to_node == n.from_node || s.to_node == n.to_node;
      const bool from_joins = s.from_node == n.from_node || s.from_node == n.to_node;
      if (!to_joins && !from_joins)
        throw std::invalid_argument("route: segments '" + ids[k] + "' and '" + ids[k + 1] + "' do not meet");
      forward = to_joins;
      if (k > 0) forward = s.from_node == exit_node(m, route.back());
    } else if (k > 0) {
      forward = s.from_node == exit_node(m, route.back());
    }
    if (k > 0 && entry_node(m, {idx[k], forward}) != exit_node(m, route.back()))
      throw std::invalid_argument("route: segments '" + ids[k - 1] + "' and '" + ids[k] + "' do not meet");
    if (!forward && s.oneway)
      throw std::invalid_argument("route: segment '" + ids[k] + "' is one-way the other direction");
    route.push_back({idx[k], forward});
  }
  return route;
}

}  // namespace urbantoll::sim
