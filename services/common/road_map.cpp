#include "common/road_map.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <vector>

#include "tolling/map/osm_import.hpp"
#include "tolling/map/roads_geojson.hpp"

namespace urbantoll::service {

namespace {

/// The suffixes map::load_roads reads with the OSM import.
bool osm_file(std::string path) {
  std::transform(path.begin(), path.end(), path.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const std::string suffix : {".osm", ".pbf", ".osm.bz2", ".osm.gz"})
    if (path.size() >= suffix.size() && path.compare(path.size() - suffix.size(), suffix.size(), suffix) == 0)
      return true;
  return false;
}

constexpr const char* kDrivable =
    "drivable: highway=motorway, trunk, primary, secondary, tertiary, unclassified, residential, "
    "living_street, service and the _link roads, not closed to cars by access tags";

/// Why an OSM import gave no segment, from its counts.
std::string no_osm_road(const std::string& path, const map::ImportReport& r) {
  const std::string head = "roads " + path + " has no drivable road: ";
  if (r.highway_ways_read == 0) return head + "the file has no way tagged highway (" + kDrivable + ")";
  std::string why;
  auto part = [&why](std::int64_t n, const std::string& what) {
    if (n > 0) why += (why.empty() ? "" : ", ") + std::to_string(n) + " " + what;
  };
  part(r.ways_not_drivable, "of a class not taken as a road for cars (footway, cycleway, path, steps, ...)");
  part(r.ways_no_access, "closed to cars (access, vehicle, motor_vehicle or motorcar = no or private)");
  part(r.ways_area, "areas (area=yes)");
  part(r.ways_without_segment, "without a segment whose two nodes are in the file");
  return head + "of its " + std::to_string(r.highway_ways_read) + " highway ways, " + why + " (" + kDrivable +
         ")";
}

/// A roads GeoJSON is taken as given, but one with no segment, or only segments of classes no car
/// may drive (footway, cycleway, ...), has no road to match a vehicle on.
void check_geojson_roads(const std::string& path, const map::CityMap& city) {
  if (city.segments.empty())
    throw std::runtime_error("roads " + path + " has no drivable road: the file has no road feature");
  std::set<std::string> classes;
  for (const auto& s : city.segments) {
    if (map::highway_use(s.highway) != map::HighwayUse::NotForCars) return;
    classes.insert(s.highway);
  }
  std::string list;
  for (const auto& c : classes) list += (list.empty() ? "" : ", ") + c;
  throw std::runtime_error("roads " + path + " has no drivable road: its " +
                           std::to_string(city.segments.size()) +
                           " segments are all of classes no car drives (highway=" + list + ")");
}

}  // namespace

std::unique_ptr<map::RoadNetwork> load_road_network(const std::string& path,
                                                    std::shared_ptr<const trench::SectionIndex> sections,
                                                    std::string* summary) {
  std::vector<double> heights;
  map::CityMap city;
  if (osm_file(path)) {  // as map::load_roads, with the import's counts for the error below
    map::OsmImportOptions options;
    options.import_buildings = false;
    map::ImportReport report;
    city = map::load_osm(path, options, &report);
    if (city.segments.empty()) throw std::runtime_error(no_osm_road(path, report));
    heights.assign(city.segments.size(), std::numeric_limits<double>::quiet_NaN());
  } else {
    city = map::load_roads(path, std::nullopt, &heights);
    check_geojson_roads(path, city);
  }
  const std::size_t segments = city.segments.size(), nodes = city.nodes.size();
  auto network =
      std::make_unique<map::RoadNetwork>(std::move(city), map::RoadNetworkOptions{}, std::move(sections));
  std::size_t with_height = 0;
  for (double h : heights) with_height += std::isfinite(h);
  if (with_height > 0) network->set_segment_heights(heights);
  if (summary)
    *summary = path + ": " + std::to_string(segments) + " road segments, " + std::to_string(nodes) +
               " nodes, " +
               (with_height > 0 ? std::to_string(with_height) + " with a road height"
                                : std::string("road heights learned per vehicle"));
  return network;
}

}  // namespace urbantoll::service
