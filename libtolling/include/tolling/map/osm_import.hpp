// OpenStreetMap import: drivable ways become road segments with shared junction nodes, buildings
// (closed ways and multipolygons) become extruded footprints, all in the local ENU frame of an origin.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "gnss/frames/frames.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::map {

struct OsmImportOptions {
  /// ENU origin (radians, metres). Default: centre of the bounding box of all nodes in the file,
  /// at default_origin_height_m.
  std::optional<gnss::Geodetic> origin;
  double default_origin_height_m = 0.0;
  bool include_private_access = false;      // import ways closed to cars by access tags too
  double storey_height_m = 3.0;             // building:levels (+ roof:levels) x storey height
  bool count_roof_levels = true;            // add roof:levels to building:levels
  double default_building_height_m = 10.0;  // per-city default when no height/levels tag
  double lane_width_m = 3.25;               // width = lanes x lane width when there is no width tag
  double min_footprint_area_m2 = 1.0;       // smaller footprints (after repair) are dropped
  bool import_roads = true;
  bool import_buildings = true;
};

/// What the import read, kept and dropped (and why). Every object the import leaves out is counted
/// in exactly one "dropped"/"skipped" counter (docs/map-import.md).
struct ImportReport {
  // any object
  std::int64_t deleted_skipped = 0;  // nodes, ways, relations marked visible=false (deleted)
  // roads
  std::int64_t highway_ways_read = 0;     // ways with any highway tag
  std::int64_t ways_kept = 0;             // drivable ways that produced at least one segment
  std::int64_t ways_not_drivable = 0;     // highway class not in the drivable list
  std::int64_t ways_area = 0;             // area=yes
  std::int64_t ways_no_access = 0;        // closed to cars: access/vehicle/motor_vehicle/motorcar
                                          // no or private (when not included), see car_access_closed
  std::int64_t ways_missing_nodes = 0;    // drivable ways referencing nodes absent from the file
  std::int64_t ways_without_segment = 0;  // drivable ways left with no segment
  std::int64_t segments = 0;
  std::int64_t segments_skipped_missing_nodes = 0;
  std::int64_t road_nodes = 0;
  std::int64_t junctions = 0;  // road nodes shared by two or more ways
  // buildings
  std::int64_t buildings_read = 0;      // ways and multipolygon relations tagged building=* (not "no")
  std::int64_t buildings_kept = 0;      // OSM objects giving at least one footprint
  std::int64_t footprints = 0;          // Building entries produced (a multipolygon may give several)
  std::int64_t buildings_repaired = 0;  // invalid footprint made valid by GEOS
  std::int64_t dropped_not_closed = 0;
  std::int64_t dropped_missing_nodes = 0;    // closed way referencing nodes absent from the file
  std::int64_t dropped_missing_members = 0;  // multipolygon with member ways absent from the file
  std::int64_t dropped_assembly_failed = 0;  // multipolygon rings libosmium could not assemble
  std::int64_t dropped_degenerate = 0;       // < 3 distinct vertices or area below the minimum
  std::int64_t dropped_invalid = 0;          // GEOS could not make a valid polygon
  std::int64_t inner_rings_ignored = 0;      // courtyards are filled (Building has no holes)
  std::int64_t outer_rings_dropped = 0;      // outer rings left out of a kept building (a node without
                                             // location, degenerate or invalid); its other rings kept
  std::int64_t height_from_tag = 0, height_from_levels = 0, height_from_default = 0;
  std::int64_t height_tags_unparsed = 0;  // height/levels tags present but not understood

  std::string to_string() const;
};

/// What an OSM `highway` class is to a car. Drivable: the classes the import keeps (motorway, trunk,
/// primary, secondary, tertiary, unclassified, residential, living_street, service, and the first
/// six with "_link"). NotForCars: classes no car may drive (footway, cycleway, path, steps,
/// pedestrian, bridleway, platform, corridor, construction, proposed, raceway, bus_guideway,
/// busway, escape, elevator, via_ferrata, abandoned, disused, razed). Unknown: anything else ("track",
/// "road", a synthetic scene's "scene", no class): the import leaves it out, a roads GeoJSON keeps it.
enum class HighwayUse { Drivable, NotForCars, Unknown };
HighwayUse highway_use(std::string_view highway);

/// Whether OSM access tags close a way to cars: the most specific of `motorcar`, `motor_vehicle`,
/// `vehicle`, `access` that is given (OSM's access hierarchy: `access=no` + `motorcar=yes` is open)
/// is "no" or "private". Arguments: the tags' values, empty when absent.
bool car_access_closed(std::string_view access, std::string_view vehicle, std::string_view motor_vehicle,
                       std::string_view motorcar);

/// Reads an OSM file (XML .osm, or any format libosmium reads: .osm.pbf, .osm.bz2, .osm.gz).
/// Ids may be negative (objects an editor has not uploaded yet: segment ids "-12:0") and the objects
/// of a type may come in any id order (editors do not sort like libosmium). Throws
/// std::runtime_error naming the file and the reason for unreadable or malformed input (also an id
/// given twice for one type: a history or change file); single bad objects are skipped and counted
/// in report.
CityMap load_osm(const std::string& path, const OsmImportOptions& options = {},
                 ImportReport* report = nullptr);

}  // namespace urbantoll::map
