// OpenStreetMap import with libosmium: drivable ways -> road segments sharing junction nodes,
// buildings (closed ways, multipolygons via the area assembler) -> GEOS-cleaned ENU footprints.
// Ids of either sign (editors' new objects are negative), in any order.
#include "tolling/map/osm_import.hpp"

// libosmium's inline builders trip GCC's middle-end string warnings (false positives).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-overread"
#include <osmium/area/assembler.hpp>
#include <osmium/handler.hpp>
#include <osmium/handler/node_locations_for_ways.hpp>
#include <osmium/index/map/flex_mem.hpp>
#include <osmium/io/any_input.hpp>
#include <osmium/relations/manager_util.hpp>
#include <osmium/relations/relations_manager.hpp>
#include <osmium/visitor.hpp>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "tolling/map/footprint.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/tag_values.hpp"
#include "tolling/map/topology.hpp"

namespace urbantoll::map {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct ClassDefaults {
  std::string_view highway;
  double width_m;
  int lanes;
};
// Carriageway width and lane count by class when neither width nor lanes is tagged
// (documented in docs/map-import.md). Links: 4.0 m, 1 lane.
constexpr std::array<ClassDefaults, 9> kClassDefaults{{
    {"motorway", 7.0, 2},
    {"trunk", 7.0, 2},
    {"primary", 7.0, 2},
    {"secondary", 6.5, 2},
    {"tertiary", 6.0, 2},
    {"unclassified", 5.5, 2},
    {"residential", 5.5, 2},
    {"living_street", 4.5, 1},
    {"service", 3.5, 1},
}};
constexpr double kLinkWidthM = 4.0;

std::string_view base_class(std::string_view highway) {
  constexpr std::string_view kLink = "_link";
  if (highway.size() > kLink.size() && highway.ends_with(kLink)) {
    return highway.substr(0, highway.size() - kLink.size());
  }
  return highway;
}

const ClassDefaults* class_defaults(std::string_view base) {
  for (const auto& c : kClassDefaults) {
    if (c.highway == base) return &c;
  }
  return nullptr;
}

std::string tag(const osmium::TagList& tags, const char* key) {
  const char* v = tags.get_value_by_key(key);
  return v == nullptr ? std::string{} : std::string{v};
}

struct LonLat {
  double lon_deg = 0.0, lat_deg = 0.0;
};

struct PendingWay {
  std::int64_t id = 0;
  std::vector<std::int64_t> node_ids;
  std::vector<osmium::Location> locations;
  std::string highway, name;
  bool oneway = false, reversed = false;
  double width_m = 0.0;
  int lanes = 1;
};

struct PendingBuilding {
  std::int64_t id = 0;
  std::vector<std::vector<LonLat>> outers;
  int rings_missing_nodes = 0;  // outer rings left out for a node without location
  double height_m = 0.0;
  HeightSource source = HeightSource::CityDefault;
};

struct Bounds {
  double min_lon = std::numeric_limits<double>::infinity(), max_lon = -min_lon;
  double min_lat = min_lon, max_lat = -min_lon;
  bool empty() const { return !(min_lon <= max_lon); }
  void add(const osmium::Location& l) {
    min_lon = std::min(min_lon, l.lon());
    max_lon = std::max(max_lon, l.lon());
    min_lat = std::min(min_lat, l.lat());
    max_lat = std::max(max_lat, l.lat());
  }
};

bool is_building(const osmium::TagList& tags) {
  const char* b = tags.get_value_by_key("building");
  return b != nullptr && std::string_view{b} != "no";
}

bool is_building_multipolygon(const osmium::TagList& tags) {
  const char* type = tags.get_value_by_key("type");
  return type != nullptr && std::string_view{type} == "multipolygon" && is_building(tags);
}

using LocationIndex = osmium::index::map::FlexMem<osmium::unsigned_object_id_type, osmium::Location>;

/// Node locations attached to ways, for ids of both signs. libosmium stores negative ids in a
/// second index whose default is a dummy that drops them: with it, every new node of an editor's
/// file went missing, so its new ways had no segment ("the map has no road segment"). Deleted
/// nodes (visible=false) give no location. Errors are ignored: a missing node leaves an invalid
/// location, handled (and counted) per object.
class NodeLocations : public osmium::handler::Handler {
 public:
  NodeLocations() : locations_(positive_, negative_) { locations_.ignore_errors(); }
  void node(const osmium::Node& n) {
    if (n.visible()) locations_.node(n);
  }
  void way(osmium::Way& w) { locations_.way(w); }

 private:
  LocationIndex positive_, negative_;
  osmium::handler::NodeLocationsForWays<LocationIndex, LocationIndex> locations_;
};

/// Assembles building multipolygon relations. Like libosmium's MultipolygonManager, except:
/// (1) no input order check. Files written by editors or by hand need not follow libosmium's
/// order (negative ids by absolute value, then positive): one sorted by signed id (-3 before -2)
/// is refused by the check ("Way IDs out of order"). The check is not needed for correctness: the members
/// database is sorted after pass 1 and searched by id. The uniqueness it also enforced is checked by
/// IdRegister. (2) Only type=multipolygon with a building tag (not type=boundary), the same test
/// as Collector's count, so that dropped_assembly_failed is exact. (3) No areas from closed ways:
/// Collector reads building ways itself.
class BuildingAreaManager
    : public osmium::relations::RelationsManager<BuildingAreaManager, false, true, false, false> {
 public:
  explicit BuildingAreaManager(const osmium::area::Assembler::config_type& config) : config_(config) {}

  bool new_relation(const osmium::Relation& r) const {
    if (!r.visible() || !is_building_multipolygon(r.tags())) return false;
    return std::any_of(r.members().cbegin(), r.members().cend(),
                       [](const osmium::RelationMember& m) { return m.type() == osmium::item_type::way; });
  }

  void complete_relation(const osmium::Relation& relation) {
    std::vector<const osmium::Way*> ways;
    ways.reserve(relation.members().size());
    for (const auto& member : relation.members()) {
      if (member.ref() != 0) ways.push_back(this->get_member_way(member.ref()));  // 0: not a way
    }
    try {
      osmium::area::Assembler assembler{config_};
      assembler(relation, ways, this->buffer());
    } catch (const osmium::invalid_location&) {
      // A member node without location: no area, counted in dropped_assembly_failed.
    }
  }

 private:
  osmium::area::Assembler::config_type config_;
};

/// The ids seen per object type, to refuse a file giving one id twice (a history or change file:
/// the relations manager requires unique ids, and a node given twice would have two locations).
/// libosmium's order check used to catch this as a side effect; ids are now accepted in any order.
class IdRegister {
 public:
  void add(osmium::item_type type, std::int64_t id) { ids_[slot(type)].push_back(id); }
  /// Throws std::runtime_error naming the first duplicate.
  void check() {
    constexpr std::array<const char*, 3> kNames{"node", "way", "relation"};
    for (std::size_t t = 0; t < ids_.size(); ++t) {
      auto& v = ids_[t];
      std::sort(v.begin(), v.end());
      if (const auto it = std::adjacent_find(v.begin(), v.end()); it != v.end()) {
        throw std::runtime_error(std::string(kNames[t]) + " id " + std::to_string(*it) +
                                 " appears twice (a history or change file?)");
      }
    }
  }

 private:
  static std::size_t slot(osmium::item_type type) {
    return type == osmium::item_type::node ? 0 : type == osmium::item_type::way ? 1 : 2;
  }
  std::array<std::vector<std::int64_t>, 3> ids_;
};

/// Height from height, else (building:levels [+ roof:levels]) x storey height, else the default.
void set_height(const osmium::TagList& tags, const OsmImportOptions& options, ImportReport& report,
                PendingBuilding& b) {
  const std::string height_tag = tag(tags, "height");
  const std::string levels_tag = tag(tags, "building:levels");
  const auto height = parse_metres(height_tag);
  const auto levels = parse_levels(levels_tag);
  const auto roof_levels = parse_levels(tag(tags, "roof:levels"));
  if (!height_tag.empty() && !height) ++report.height_tags_unparsed;
  if (height) {
    b.height_m = *height;
    b.source = HeightSource::TagHeight;
  } else if (levels && *levels > 0.0) {
    const double roof = (options.count_roof_levels && roof_levels) ? *roof_levels : 0.0;
    b.height_m = (*levels + roof) * options.storey_height_m;
    b.source = HeightSource::BuildingLevels;
  } else {
    if (!levels_tag.empty()) ++report.height_tags_unparsed;
    b.height_m = options.default_building_height_m;
    b.source = HeightSource::CityDefault;
  }
}

/// Second-pass handler: nodes (bounds), ways (roads, building bookkeeping), relations (building
/// bookkeeping). Areas are handled by AreaCollector.
class Collector : public osmium::handler::Handler {
 public:
  Collector(const OsmImportOptions& options, ImportReport& report) : options_(options), report_(report) {}

  void node(const osmium::Node& n) {
    ids_.add(osmium::item_type::node, n.id());
    if (!n.visible()) {
      ++report_.deleted_skipped;
      return;
    }
    if (n.location().valid()) bounds_.add(n.location());
  }

  void way(const osmium::Way& w) {
    ids_.add(osmium::item_type::way, w.id());
    if (!w.visible()) {
      ++report_.deleted_skipped;
      return;
    }
    const auto& tags = w.tags();
    if (options_.import_buildings && is_building(tags)) {
      ++report_.buildings_read;
      building_way(w);
    }
    if (!options_.import_roads) return;
    const char* hw = tags.get_value_by_key("highway");
    if (hw == nullptr) return;
    ++report_.highway_ways_read;
    const std::string highway{hw};
    const std::string_view base = base_class(highway);
    const ClassDefaults* defaults = class_defaults(base);
    if (defaults == nullptr) {
      ++report_.ways_not_drivable;
      return;
    }
    if (tag(tags, "area") == "yes") {
      ++report_.ways_area;
      return;
    }
    if (!options_.include_private_access &&
        car_access_closed(tag(tags, "access"), tag(tags, "vehicle"), tag(tags, "motor_vehicle"),
                          tag(tags, "motorcar"))) {
      ++report_.ways_no_access;
      return;
    }
    PendingWay p;
    p.id = w.id();
    p.highway = highway;
    p.name = tag(tags, "name");
    bool missing = false;
    for (const auto& nr : w.nodes()) {
      if (!p.node_ids.empty() && p.node_ids.back() == nr.ref()) continue;  // repeated node
      p.node_ids.push_back(nr.ref());
      p.locations.push_back(nr.location());
      if (!nr.location().valid()) missing = true;
    }
    if (missing) ++report_.ways_missing_nodes;

    const std::string oneway = tag(tags, "oneway");
    const std::string junction = tag(tags, "junction");
    if (oneway == "yes" || oneway == "1" || oneway == "true") {
      p.oneway = true;
    } else if (oneway == "-1" || oneway == "reverse") {
      p.oneway = true;
      p.reversed = true;
    } else if (oneway == "no" || oneway == "false" || oneway == "0") {
      p.oneway = false;
    } else {
      // Implied oneway: roundabouts and motorways (and their links).
      p.oneway = junction == "roundabout" || junction == "circular" || base == "motorway";
    }

    const auto lanes_tag = parse_count(tag(tags, "lanes"));
    const auto width_tag = parse_metres(tag(tags, "width"));
    const bool is_link = base.size() != highway.size();
    p.lanes = lanes_tag ? *lanes_tag : (is_link ? 1 : defaults->lanes);
    if (width_tag) {
      p.width_m = *width_tag;
    } else if (lanes_tag) {
      p.width_m = *lanes_tag * options_.lane_width_m;
    } else {
      p.width_m = is_link ? kLinkWidthM : defaults->width_m;
    }
    ways_.push_back(std::move(p));
  }

  void relation(const osmium::Relation& r) {
    ids_.add(osmium::item_type::relation, r.id());
    if (!r.visible()) {
      ++report_.deleted_skipped;
      return;
    }
    if (!options_.import_buildings) return;
    if (is_building_multipolygon(r.tags())) {
      ++report_.buildings_read;
      ++relations_;
    }
  }

  const Bounds& bounds() const { return bounds_; }
  std::vector<PendingWay>& ways() { return ways_; }
  std::vector<PendingBuilding>& buildings() { return buildings_; }
  std::int64_t relations() const { return relations_; }
  IdRegister& ids() { return ids_; }

 private:
  // Closed building ways are read directly (not through the area assembler, which rejects
  // self-intersecting rings) so that GEOS can repair them.
  void building_way(const osmium::Way& w) {
    if (!w.ends_have_same_id() || w.nodes().size() < 4) {
      ++report_.dropped_not_closed;
      return;
    }
    std::vector<LonLat> ring;
    for (const auto& nr : w.nodes()) {
      if (!nr.location().valid()) {
        ++report_.dropped_missing_nodes;
        return;
      }
      ring.push_back({nr.location().lon(), nr.location().lat()});
    }
    PendingBuilding b;
    b.id = w.id();
    b.outers.push_back(std::move(ring));
    set_height(w.tags(), options_, report_, b);
    buildings_.push_back(std::move(b));
  }

 private:
  const OsmImportOptions& options_;
  ImportReport& report_;
  Bounds bounds_;
  std::vector<PendingWay> ways_;
  std::vector<PendingBuilding> buildings_;
  std::int64_t relations_ = 0;  // building multipolygon relations read
  IdRegister ids_;
};

class AreaCollector : public osmium::handler::Handler {
 public:
  AreaCollector(const OsmImportOptions& options, ImportReport& report) : options_(options), report_(report) {}

  void area(const osmium::Area& a) {
    if (a.from_way() || !is_building(a.tags())) return;  // closed ways: see Collector
    PendingBuilding b;
    b.id = a.orig_id();
    for (const auto& outer : a.outer_rings()) {
      std::vector<LonLat> ring;
      bool valid = true;
      for (const auto& nr : outer) {
        if (!nr.location().valid()) {
          valid = false;
          break;
        }
        ring.push_back({nr.location().lon(), nr.location().lat()});
      }
      if (valid) {
        b.outers.push_back(std::move(ring));
      } else {
        ++b.rings_missing_nodes;
      }
      for (const auto& inner : a.inner_rings(outer)) {
        (void)inner;
        ++report_.inner_rings_ignored;
      }
    }
    if (b.outers.empty()) return;  // counted as assembly failure at the end
    ++assembled_;

    set_height(a.tags(), options_, report_, b);
    buildings_.push_back(std::move(b));
  }

  std::vector<PendingBuilding>& buildings() { return buildings_; }
  std::int64_t assembled() const { return assembled_; }

 private:
  const OsmImportOptions& options_;
  ImportReport& report_;
  std::vector<PendingBuilding> buildings_;
  std::int64_t assembled_ = 0;
};

class EnuConverter {
 public:
  explicit EnuConverter(const gnss::Geodetic& origin) : frame_(origin) {}
  Eigen::Vector2d operator()(double lon_deg, double lat_deg) const {
    return frame_.to_en(lat_deg * kDegToRad, lon_deg * kDegToRad);
  }

 private:
  LocalFrame frame_;
};

void build_roads(std::vector<PendingWay>& ways, const EnuConverter& to_enu, CityMap& map,
                 ImportReport& report) {
  std::unordered_map<std::int64_t, std::uint32_t> node_index;
  std::vector<std::int64_t> first_way;  // per road node: first way using it
  std::vector<bool> shared;
  auto index_of = [&](std::int64_t osm_id, const osmium::Location& loc, std::int64_t way_id) {
    auto [it, inserted] = node_index.try_emplace(osm_id, static_cast<std::uint32_t>(map.nodes.size()));
    if (inserted) {
      map.nodes.push_back({osm_id, to_enu(loc.lon(), loc.lat())});
      first_way.push_back(way_id);
      shared.push_back(false);
    } else if (first_way[it->second] != way_id) {
      shared[it->second] = true;
    }
    return it->second;
  };
  for (const auto& w : ways) {
    int made = 0;
    for (std::size_t k = 0; k + 1 < w.node_ids.size(); ++k) {
      if (!w.locations[k].valid() || !w.locations[k + 1].valid()) {
        ++report.segments_skipped_missing_nodes;
        continue;
      }
      RoadSegment s;
      s.index_in_way = static_cast<int>(k);
      s.id = std::to_string(w.id) + ":" + std::to_string(k);
      s.way_id = w.id;
      const std::uint32_t a = index_of(w.node_ids[k], w.locations[k], w.id);
      const std::uint32_t b = index_of(w.node_ids[k + 1], w.locations[k + 1], w.id);
      s.from_node = w.reversed ? b : a;
      s.to_node = w.reversed ? a : b;
      s.length_m = (map.nodes[b].en_m - map.nodes[a].en_m).norm();
      s.width_m = w.width_m;
      s.lanes = w.lanes;
      s.oneway = w.oneway;
      s.highway = w.highway;
      s.name = w.name;
      map.segments.push_back(std::move(s));
      ++made;
    }
    if (made > 0) {
      ++report.ways_kept;
    } else {
      ++report.ways_without_segment;
    }
  }
  report.segments = static_cast<std::int64_t>(map.segments.size());
  report.road_nodes = static_cast<std::int64_t>(map.nodes.size());
  report.junctions = std::count(shared.begin(), shared.end(), true);
}

void build_buildings(const std::vector<PendingBuilding>& pending, const EnuConverter& to_enu,
                     const OsmImportOptions& options, CityMap& map, ImportReport& report) {
  const FootprintCleaner cleaner(options.min_footprint_area_m2);
  for (const auto& p : pending) {
    bool any = false, repaired = false, degenerate = false;
    std::int64_t rings_dropped = p.rings_missing_nodes;
    for (const auto& outer : p.outers) {
      std::vector<Eigen::Vector2d> ring;
      ring.reserve(outer.size());
      for (const auto& ll : outer) ring.push_back(to_enu(ll.lon_deg, ll.lat_deg));
      auto cleaned = cleaner.clean(ring);
      if (cleaned.status == FootprintStatus::Repaired) repaired = true;
      if (cleaned.status == FootprintStatus::Degenerate) degenerate = true;
      if (cleaned.polygons.empty()) ++rings_dropped;
      for (auto& poly : cleaned.polygons) {
        Building b;
        b.id = p.id;
        b.footprint_en_m = std::move(poly);
        b.height_m = p.height_m;
        b.height_source = p.source;
        map.buildings.push_back(std::move(b));
        any = true;
      }
    }
    if (any) {
      ++report.buildings_kept;
      report.outer_rings_dropped += rings_dropped;
      if (repaired) ++report.buildings_repaired;
      switch (p.source) {
        case HeightSource::TagHeight:
          ++report.height_from_tag;
          break;
        case HeightSource::BuildingLevels:
          ++report.height_from_levels;
          break;
        default:
          ++report.height_from_default;
          break;
      }
    } else if (degenerate) {
      ++report.dropped_degenerate;
    } else {
      ++report.dropped_invalid;
    }
  }
  report.footprints = static_cast<std::int64_t>(map.buildings.size());
}

}  // namespace

HighwayUse highway_use(std::string_view highway) {
  if (class_defaults(base_class(highway)) != nullptr) return HighwayUse::Drivable;
  static constexpr std::array<std::string_view, 19> kNotForCars{
      "footway",  "cycleway",     "path",      "steps",   "pedestrian",   "bridleway", "platform",
      "corridor", "construction", "proposed",  "raceway", "bus_guideway", "busway",    "escape",
      "elevator", "via_ferrata",  "abandoned", "disused", "razed"};
  return std::find(kNotForCars.begin(), kNotForCars.end(), highway) != kNotForCars.end()
             ? HighwayUse::NotForCars
             : HighwayUse::Unknown;
}

bool car_access_closed(std::string_view access, std::string_view vehicle, std::string_view motor_vehicle,
                       std::string_view motorcar) {
  for (const std::string_view v : {motorcar, motor_vehicle, vehicle, access})
    if (!v.empty()) return v == "no" || v == "private";
  return false;
}

std::string ImportReport::to_string() const {
  std::ostringstream o;
  o << "deleted objects skipped " << deleted_skipped << "; highway ways read " << highway_ways_read
    << ", kept " << ways_kept << " (not drivable " << ways_not_drivable << ", area " << ways_area
    << ", no access " << ways_no_access << ", with missing nodes " << ways_missing_nodes
    << ", without segment " << ways_without_segment << "); segments " << segments
    << " (skipped for missing nodes " << segments_skipped_missing_nodes << "), road nodes " << road_nodes
    << ", junctions " << junctions << "; buildings read " << buildings_read << ", kept " << buildings_kept
    << " (" << footprints << " footprints), repaired " << buildings_repaired << ", dropped: not closed "
    << dropped_not_closed << ", missing nodes " << dropped_missing_nodes << ", missing members "
    << dropped_missing_members << ", assembly failed " << dropped_assembly_failed << ", degenerate "
    << dropped_degenerate << ", invalid " << dropped_invalid << "; inner rings ignored "
    << inner_rings_ignored << ", outer rings dropped " << outer_rings_dropped << "; heights from tag "
    << height_from_tag << ", levels " << height_from_levels << ", default " << height_from_default
    << ", unparsed tags " << height_tags_unparsed;
  return o.str();
}

CityMap load_osm(const std::string& path, const OsmImportOptions& options, ImportReport* report_out) {
  const std::string where = "OSM import of '" + path + "': ";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw std::runtime_error(where + "not a readable file");
  if (std::filesystem::file_size(path, ec) == 0) throw std::runtime_error(where + "empty file");

  ImportReport report;
  Collector collector(options, report);
  AreaCollector areas(options, report);
  try {
    const osmium::io::File file{path};
    osmium::area::Assembler::config_type assembler_config;
    assembler_config.create_empty_areas = false;
    BuildingAreaManager mp_manager{assembler_config};
    if (options.import_buildings) osmium::relations::read_relations(file, mp_manager);

    NodeLocations locations;

    osmium::io::Reader reader{file, osmium::osm_entity_bits::nwr};
    if (options.import_buildings) {
      osmium::apply(
          reader, locations, collector,
          mp_manager.handler([&areas](osmium::memory::Buffer&& buffer) { osmium::apply(buffer, areas); }));
    } else {
      osmium::apply(reader, locations, collector);
    }
    reader.close();
    mp_manager.for_each_incomplete_relation(
        [&](const osmium::relations::RelationHandle&) { ++report.dropped_missing_members; });
    collector.ids().check();
  } catch (const std::exception& e) {
    throw std::runtime_error(where + e.what());
  }

  if (options.import_buildings) {
    report.dropped_assembly_failed =
        std::max<std::int64_t>(0, collector.relations() - areas.assembled() - report.dropped_missing_members);
  }
  auto& pending = collector.buildings();
  for (auto& b : areas.buildings()) pending.push_back(std::move(b));

  CityMap map;
  if (options.origin) {
    map.origin = *options.origin;
  } else {
    const Bounds& b = collector.bounds();
    if (b.empty()) throw std::runtime_error(where + "no node with a location; cannot choose an origin");
    map.origin = gnss::Geodetic{0.5 * (b.min_lat + b.max_lat) * kDegToRad,
                                0.5 * (b.min_lon + b.max_lon) * kDegToRad, options.default_origin_height_m};
  }
  const EnuConverter to_enu(map.origin);
  build_roads(collector.ways(), to_enu, map, report);
  build_buildings(pending, to_enu, options, map, report);
  build_segments_at_node(map);
  if (report_out != nullptr) *report_out = report;
  return map;
}

}  // namespace urbantoll::map
