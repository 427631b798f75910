// Lon/lat boxes of zones and roads, and the zones a road map enters (clipped segment by segment).
#include "tolling/zones/zone_coverage.hpp"

#include <algorithm>
#include <array>
#include <cstdio>

#include "gnss/core/constants.hpp"
#include "tolling/map/local_frame.hpp"

namespace urbantoll::zones {

void LonLatBox::add(double lon_deg, double lat_deg) {
  west_deg = std::min(west_deg, lon_deg);
  east_deg = std::max(east_deg, lon_deg);
  south_deg = std::min(south_deg, lat_deg);
  north_deg = std::max(north_deg, lat_deg);
}

void LonLatBox::add(const LonLatBox& other) {
  if (other.empty()) return;
  add(other.west_deg, other.south_deg);
  add(other.east_deg, other.north_deg);
}

bool LonLatBox::intersects(const LonLatBox& o) const {
  return !empty() && !o.empty() && west_deg <= o.east_deg && o.west_deg <= east_deg &&
         south_deg <= o.north_deg && o.south_deg <= north_deg;
}

std::string LonLatBox::to_string() const {
  if (empty()) return "empty";
  std::array<char, 128> buf{};
  std::snprintf(buf.data(), buf.size(), "lon %.4f..%.4f, lat %.4f..%.4f", west_deg, east_deg, south_deg,
                north_deg);
  return buf.data();
}

LonLatBox lon_lat_box(const Zone& zone) {
  LonLatBox box;
  for (const auto& polygon : zone.polygons) {
    for (const auto& p : polygon.outer) box.add(p.x(), p.y());
    for (const auto& hole : polygon.holes)
      for (const auto& p : hole) box.add(p.x(), p.y());
  }
  return box;
}

LonLatBox lon_lat_box(const ZoneSet& zones) {
  LonLatBox box;
  for (const auto& z : zones.zones()) box.add(lon_lat_box(z));
  return box;
}

LonLatBox road_box(const map::CityMap& map) {
  const map::LocalFrame frame(map.origin);
  std::vector<bool> seen(map.nodes.size(), false);
  LonLatBox box;
  for (const auto& s : map.segments) {
    for (const std::uint32_t n : {s.from_node, s.to_node}) {
      if (n >= map.nodes.size() || seen[n]) continue;
      seen[n] = true;
      const gnss::Geodetic g = frame.to_geodetic(map.nodes[n].en_m);
      box.add(g.lon_rad * gnss::kRadToDeg, g.lat_rad * gnss::kRadToDeg);
    }
  }
  return box;
}

std::size_t RoadCoverage::reached_count() const {
  return static_cast<std::size_t>(std::count(reached.begin(), reached.end(), true));
}

RoadCoverage road_coverage(const ZoneSet& zones, const PlanarZones& planar, const map::CityMap& map) {
  RoadCoverage c;
  c.zones_box = lon_lat_box(zones);
  c.roads_box = road_box(map);
  const std::size_t n = zones.zones().size();
  c.reached.assign(n, false);
  // Zones whose box misses the roads' box are decided (not reached) without the planar test.
  std::size_t open = 0;
  std::vector<bool> candidate(n, false);
  for (std::size_t z = 0; z < n; ++z) {
    candidate[z] = lon_lat_box(zones.zones()[z]).intersects(c.roads_box);
    open += candidate[z];
  }
  std::vector<ZoneInterval> stretches;
  std::array<Eigen::Vector2d, 2> line;
  for (const auto& s : map.segments) {
    if (open == 0) break;
    if (s.from_node >= map.nodes.size() || s.to_node >= map.nodes.size()) continue;
    line = {map.nodes[s.from_node].en_m, map.nodes[s.to_node].en_m};
    if (line[0] == line[1]) continue;
    stretches.clear();
    planar.clip(line, stretches);
    for (const auto& st : stretches) {
      if (st.zone >= n || !candidate[st.zone] || c.reached[st.zone]) continue;
      c.reached[st.zone] = true;
      --open;
    }
  }
  return c;
}

}  // namespace urbantoll::zones
