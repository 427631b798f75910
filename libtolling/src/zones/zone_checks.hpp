// Checks of zone geometry shared by the file readers and ZoneSet: ring shape and coordinates,
// polygon validity (GEOS reason), and the nesting of polygons of one zone into holes.
#pragma once

#include <string>

#include "geos_context.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::zones::detail {

/// Throws ZoneError "<where>: ..." when the ring is not closed, has < 4 points, or has a coordinate
/// that is not finite or out of range (lon [-180, 180], lat [-90, 90]).
void check_ring(const Zone::Ring& ring, const std::string& where);
/// Throws ZoneError "<where>: invalid polygon: <GEOS reason>" (self-intersection, hole outside...).
void check_polygon(const GeosContext& geos, const Zone::Polygon& polygon, const std::string& where);
/// A polygon of the zone whose outer ring lies inside another's (and has no holes) becomes a hole
/// of the innermost such polygon at even nesting depth. Throws ZoneError on ambiguous nesting.
void nest_holes(const GeosContext& geos, Zone& zone, const std::string& where);

}  // namespace urbantoll::zones::detail
