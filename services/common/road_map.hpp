// The road map as `solve` and `serve` load it: roads from OSM or GeoJSON (with their street
// sections when given), indexed as libgnss's RoadCandidates (libtolling's RoadNetwork).
#pragma once

#include <memory>
#include <string>

#include "tolling/map/road_network.hpp"
#include "tolling/trench/section_index.hpp"

namespace urbantoll::service {

/// Reads a roads file (.osm, .osm.pbf, .osm.bz2, .osm.gz, .geojson, .json) and indexes it;
/// `sections` (may be null) answers each segment's street section. Throws std::runtime_error
/// naming the file: unreadable, malformed, or no drivable road ("roads F has no drivable road: "
/// and why: an OSM file's highway ways by reason left out, a GeoJSON without features or whose
/// segments are all of classes no car drives, map::highway_use). `summary` (optional) receives a
/// one-line description.
std::unique_ptr<map::RoadNetwork> load_road_network(const std::string& path,
                                                    std::shared_ptr<const trench::SectionIndex> sections,
                                                    std::string* summary = nullptr);

}  // namespace urbantoll::service
