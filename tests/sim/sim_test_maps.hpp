// Hand-made city maps for the simulator tests: an open-sky square loop of roads, optionally with
// a long building along one side (a half canyon).
#pragma once

#include <cstdint>
#include <string>

#include "gnss/core/constants.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim::testing {

/// Square loop of side side_m (4 two-way segments "loop:0".."loop:3"), origin near Paris.
inline map::CityMap square_loop(double side_m = 400.0) {
  map::CityMap m;
  m.origin = gnss::Geodetic{48.8566 * gnss::kDegToRad, 2.3522 * gnss::kDegToRad, 80.0};
  const double s = side_m;
  for (const auto& p :
       {Eigen::Vector2d(0, 0), Eigen::Vector2d(s, 0), Eigen::Vector2d(s, s), Eigen::Vector2d(0, s)})
    m.nodes.push_back(map::RoadNode{0, p});
  for (std::uint32_t k = 0; k < 4; ++k) {
    map::RoadSegment seg;
    seg.id = "loop:" + std::to_string(k);
    seg.way_id = 1;
    seg.index_in_way = static_cast<int>(k);
    seg.from_node = k;
    seg.to_node = (k + 1) % 4;
    seg.length_m = s;
    seg.width_m = 7.0;
    seg.lanes = 2;
    seg.highway = "scene";
    m.segments.push_back(seg);
  }
  m.segments_at_node = {{0, 3}, {0, 1}, {1, 2}, {2, 3}};
  return m;
}

/// The loop with its southern road in a canyon: a 40 m high building along its north side and a
/// 12 m high one along its south side, both 10 m deep, 10 m from the centre line.
inline map::CityMap loop_with_wall(double side_m = 400.0) {
  map::CityMap m = square_loop(side_m);
  map::Building b;
  b.id = 1;
  b.footprint_en_m = {{20, 10}, {side_m - 20, 10}, {side_m - 20, 20}, {20, 20}};
  b.height_m = 40.0;
  b.height_source = map::HeightSource::Scene;
  m.buildings.push_back(b);
  b.id = 2;
  b.footprint_en_m = {{20, -20}, {side_m - 20, -20}, {side_m - 20, -10}, {20, -10}};
  b.height_m = 12.0;
  m.buildings.push_back(b);
  return m;
}

}  // namespace urbantoll::sim::testing
