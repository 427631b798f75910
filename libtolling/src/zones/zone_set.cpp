// ZoneSet: validation of zones given in WGS-84 (ids unique, rings and polygons valid, nested
// polygons turned into holes) and lookup by id.
#include "tolling/zones/zone_set.hpp"

#include "zone_checks.hpp"

namespace urbantoll::zones {

std::string ZoneLoadOptions::validate() const {
  if (zone_id.empty() && !zone_name.empty()) return "zone_name given without zone_id";
  return "";
}

ZoneSet::ZoneSet(std::vector<Zone> zones) : zones_(std::move(zones)) {
  const detail::GeosContext geos;
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    Zone& zone = zones_[z];
    const std::string where = "zone " + std::to_string(z) + " '" + zone.id + "'";
    if (zone.id.empty()) throw ZoneError(where + ": empty id");
    for (std::size_t k = 0; k < z; ++k) {
      if (zones_[k].id == zone.id) throw ZoneError(where + ": id also used by zone " + std::to_string(k));
    }
    if (zone.polygons.empty()) throw ZoneError(where + ": no polygon");
    if (zone.properties_json.empty()) zone.properties_json = "{}";
    for (std::size_t p = 0; p < zone.polygons.size(); ++p) {
      const std::string at = where + " polygon " + std::to_string(p);
      detail::check_ring(zone.polygons[p].outer, at + " outer");
      for (std::size_t h = 0; h < zone.polygons[p].holes.size(); ++h) {
        detail::check_ring(zone.polygons[p].holes[h], at + " hole " + std::to_string(h));
      }
      detail::check_polygon(geos, zone.polygons[p], at);
    }
    detail::nest_holes(geos, zone, where);
  }
}

int ZoneSet::find(const std::string& id) const {
  for (std::size_t z = 0; z < zones_.size(); ++z) {
    if (zones_[z].id == id) return static_cast<int>(z);
  }
  return -1;
}

}  // namespace urbantoll::zones
