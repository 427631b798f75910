// Zone geometry checks: closed rings of >= 4 finite WGS-84 points, GEOS validity with its reason,
// and nesting (a ring of a zone inside another ring of the same zone is a hole, even-odd).
#include "zone_checks.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::zones::detail {

namespace {

std::string coord_text(const Eigen::Vector2d& p) {
  std::string out("(");  // appended, not "(" + ...: GCC 12 -O3 warns falsely (-Wrestrict) on that
  out += std::to_string(p.x());
  out += ", ";
  out += std::to_string(p.y());
  out += ")";
  return out;
}

/// Whether polygon a's outer ring lies inside (or on) polygon b's outer ring.
bool outer_within(const GeosContext& geos, const Zone::Polygon& a, const Zone::Polygon& b) {
  const auto ga = geos.polygon(a.outer, {});
  const auto gb = geos.polygon(b.outer, {});
  if (!ga || !gb) return false;
  return GEOSCoveredBy_r(geos.get(), ga.get(), gb.get()) == 1;
}

}  // namespace

void check_ring(const Zone::Ring& ring, const std::string& where) {
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d& p = ring[i];
    const std::string at = where + "/" + std::to_string(i);
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) throw ZoneError(at + ": coordinate is not finite");
    if (std::abs(p.x()) > 180.0)
      throw ZoneError(at + ": longitude " + std::to_string(p.x()) + " out of [-180, 180]");
    if (std::abs(p.y()) > 90.0)
      throw ZoneError(at + ": latitude " + std::to_string(p.y()) + " out of [-90, 90]");
  }
  if (ring.size() < 4) {
    throw ZoneError(where + ": ring of " + std::to_string(ring.size()) +
                    " points (a closed ring needs >= 4)");
  }
  if (ring.front() != ring.back()) {
    throw ZoneError(where + ": ring not closed (first " + coord_text(ring.front()) + " != last " +
                    coord_text(ring.back()) + ")");
  }
}

void check_polygon(const GeosContext& geos, const Zone::Polygon& polygon, const std::string& where) {
  const auto g = geos.polygon(polygon.outer, polygon.holes);
  if (!g) throw ZoneError(where + ": GEOS refuses the polygon: " + geos.last_message());
  char* reason = GEOSisValidReason_r(geos.get(), g.get());
  const std::string text = reason != nullptr ? reason : "unknown";
  GEOSFree_r(geos.get(), reason);
  if (text != "Valid Geometry") throw ZoneError(where + ": invalid polygon: " + text);
}

void nest_holes(const GeosContext& geos, Zone& zone, const std::string& where) {
  const std::size_t n = zone.polygons.size();
  if (n < 2) return;
  std::vector<std::vector<std::size_t>> containers(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < n; ++j) {
      if (i != j && outer_within(geos, zone.polygons[i], zone.polygons[j])) containers[i].push_back(j);
    }
  }
  std::vector<bool> is_hole(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j : containers[i]) {
      if (std::find(containers[j].begin(), containers[j].end(), i) != containers[j].end()) {
        throw ZoneError(where + ": polygons " + std::to_string(i) + " and " + std::to_string(j) +
                        " have the same outer ring");
      }
    }
    if (containers[i].size() % 2 == 0) continue;
    if (!zone.polygons[i].holes.empty()) {
      throw ZoneError(where + ": polygon " + std::to_string(i) +
                      " lies inside another polygon of the zone and has holes itself");
    }
    is_hole[i] = true;
  }
  // The parent of a hole: its container with one container fewer (the innermost outer around it).
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_hole[i]) continue;
    for (std::size_t j : containers[i]) {
      if (containers[j].size() + 1 == containers[i].size()) {
        zone.polygons[j].holes.push_back(zone.polygons[i].outer);
        break;
      }
    }
  }
  std::vector<Zone::Polygon> kept;
  for (std::size_t i = 0; i < n; ++i) {
    if (!is_hole[i]) kept.push_back(std::move(zone.polygons[i]));
  }
  zone.polygons = std::move(kept);
}

}  // namespace urbantoll::zones::detail
