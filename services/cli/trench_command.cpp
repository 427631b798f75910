// `urbantoll trench`: the Urban Trench's street sections (docs/urban-trench.md). This file defines
// the `trench` command and its subcommand `derive` (sections from the map's buildings); other
// subcommands (`learn` ...) live in their own files and are handed to add_trench_command.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "commands.hpp"
#include "tolling/map/geojson.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/map/topology.hpp"
#include "tolling/trench/section_derive.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::cli {
namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;

struct DeriveArgs {
  std::string city;
  std::string roads;
  std::string out;
  std::string driving_side = "right";
  double default_height_m = 10.0;
  bool quiet = false;
  trench::DeriveOptions options;
};

bool ends_with(std::string s, const std::string& suffix) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool is_geojson(const std::string& path) { return ends_with(path, ".geojson") || ends_with(path, ".json"); }

json read_json(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw std::runtime_error("'" + path + "': not valid JSON: " + e.what());
  }
}

/// The frame a file of ours was written in (the `urbantoll_origin` foreign member), if any.
std::optional<gnss::Geodetic> file_origin(const json& root) {
  const auto o = root.find("urbantoll_origin");
  if (o == root.end() || !o->is_object()) return std::nullopt;
  const auto lat = o->find("lat_deg"), lon = o->find("lon_deg");
  if (lat == o->end() || lon == o->end() || !lat->is_number() || !lon->is_number()) return std::nullopt;
  const auto h = o->find("height_m");
  return gnss::Geodetic{lat->get<double>() * kDegToRad, lon->get<double>() * kDegToRad,
                        (h != o->end() && h->is_number()) ? h->get<double>() : 0.0};
}

/// Roads from a GeoJSON file as `urbantoll sim` writes it (map::roads_to_geojson: one LineString per
/// segment, from -> to, with id, way_id, highway, oneway, width_m, lanes, name). libtolling reads
/// only buildings from GeoJSON (map/geojson.hpp), so this reads what derive needs: a LineString of
/// n > 2 points gives n - 1 segments "<id>:<k>"; ends at the same position (to 1e-8 degree, about
/// 1 mm) are one node. Origin: the file's urbantoll_origin, else `fallback`, else the first point.
map::CityMap read_roads_geojson(const std::string& path, const std::optional<gnss::Geodetic>& fallback) {
  const json root = read_json(path);
  const auto fail = [&](const std::string& where, const std::string& what) {
    throw std::runtime_error("roads GeoJSON '" + path + "': " + where + ": " + what);
  };
  if (!root.is_object() || root.value("type", "") != "FeatureCollection")
    fail("top level", "not a FeatureCollection");
  const auto features = root.find("features");
  if (features == root.end() || !features->is_array()) fail("top level", "no 'features' array");
  std::optional<gnss::Geodetic> origin = file_origin(root);
  if (!origin) origin = fallback;

  struct Line {
    std::vector<std::pair<double, double>> lon_lat;
    map::RoadSegment proto;
  };
  std::vector<Line> lines;
  for (std::size_t i = 0; i < features->size(); ++i) {
    const json& f = (*features)[i];
    const std::string where = "feature " + std::to_string(i + 1);
    if (!f.is_object()) fail(where, "not an object");
    const auto g = f.find("geometry");
    if (g == f.end() || !g->is_object() || g->value("type", "") != "LineString") continue;  // not a road
    const auto c = g->find("coordinates");
    if (c == g->end() || !c->is_array() || c->size() < 2) fail(where, "a LineString needs 2 positions");
    const auto p = f.find("properties");
    const json props = (p != f.end() && p->is_object()) ? *p : json::object();
    Line line;
    const auto id = props.find("id");
    if (id == props.end() || !(id->is_string() || id->is_number_integer())) fail(where, "no 'id'");
    line.proto.id = id->is_string() ? id->get<std::string>() : std::to_string(id->get<std::int64_t>());
    line.proto.way_id = props.value("way_id", std::int64_t{0});
    line.proto.highway = props.value("highway", std::string{});
    line.proto.name = props.value("name", std::string{});
    line.proto.oneway = props.value("oneway", false);
    line.proto.width_m = props.value("width_m", 0.0);
    line.proto.lanes = props.value("lanes", 1);
    for (const auto& pos : *c) {
      if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number())
        fail(where, "a position is not [lon, lat]");
      const double lon = pos[0].get<double>(), lat = pos[1].get<double>();
      if (!(std::abs(lon) <= 180.0 && std::abs(lat) <= 90.0)) fail(where, "a position is out of range");
      line.lon_lat.emplace_back(lon, lat);
    }
    if (!origin)
      origin = gnss::Geodetic{line.lon_lat[0].second * kDegToRad, line.lon_lat[0].first * kDegToRad, 0.0};
    lines.push_back(std::move(line));
  }
  map::CityMap m;
  if (!origin) fail("top level", "no LineString road");
  m.origin = *origin;
  const map::LocalFrame frame(m.origin);
  std::map<std::pair<long long, long long>, std::uint32_t> nodes;
  const auto node = [&](const std::pair<double, double>& ll) {
    const std::pair<long long, long long> key{std::llround(ll.first * 1e8), std::llround(ll.second * 1e8)};
    const auto [it, inserted] = nodes.try_emplace(key, static_cast<std::uint32_t>(m.nodes.size()));
    if (inserted) m.nodes.push_back({0, frame.to_en(ll.second * kDegToRad, ll.first * kDegToRad)});
    return it->second;
  };
  for (const auto& line : lines) {
    for (std::size_t k = 0; k + 1 < line.lon_lat.size(); ++k) {
      map::RoadSegment s = line.proto;
      if (line.lon_lat.size() > 2) s.id += ":" + std::to_string(k);
      s.index_in_way = static_cast<int>(k);
      s.from_node = node(line.lon_lat[k]);
      s.to_node = node(line.lon_lat[k + 1]);
      s.length_m = (m.nodes[s.to_node].en_m - m.nodes[s.from_node].en_m).norm();
      m.segments.push_back(std::move(s));
    }
  }
  map::build_segments_at_node(m);
  return m;
}

std::string geojson_report(const map::GeoJsonReadReport& r) {
  std::ostringstream o;
  o << "features " << r.features << ", footprints " << r.footprints << " (not polygon "
    << r.skipped_not_polygon << ", repaired " << r.repaired << ", dropped degenerate " << r.dropped_degenerate
    << ", invalid " << r.dropped_invalid << ", inner rings ignored " << r.inner_rings_ignored
    << "); heights from tag " << r.height_from_tag << ", levels " << r.height_from_levels << ", default "
    << r.height_from_default;
  return o.str();
}

/// The map derive works on: roads and buildings from one OSM file, or buildings from GeoJSON and
/// roads from --roads (OSM or roads GeoJSON), all in one frame.
map::CityMap load_city(const DeriveArgs& a, std::vector<std::string>& lines) {
  map::OsmImportOptions oo;
  oo.default_building_height_m = a.default_height_m;
  if (!is_geojson(a.city)) {
    if (!a.roads.empty())
      throw std::invalid_argument(
          "--roads goes with a buildings GeoJSON --city; an OSM --city has its roads");
    map::ImportReport report;
    map::CityMap m = map::load_osm(a.city, oo, &report);
    lines.push_back("map " + a.city + ": " + report.to_string());
    return m;
  }
  if (a.roads.empty())
    throw std::invalid_argument("a buildings GeoJSON --city needs --roads (an OSM file or a roads GeoJSON)");
  map::CityMap m;
  if (is_geojson(a.roads)) {
    m = read_roads_geojson(a.roads, file_origin(read_json(a.city)));
    lines.push_back("roads " + a.roads + ": " + std::to_string(m.segments.size()) + " segments, " +
                    std::to_string(m.nodes.size()) + " nodes");
  } else {
    oo.import_buildings = false;
    map::ImportReport report;
    m = map::load_osm(a.roads, oo, &report);
    lines.push_back("roads " + a.roads + ": " + report.to_string());
  }
  map::GeoJsonBuildingOptions bo;
  bo.default_height_m = a.default_height_m;
  map::GeoJsonReadReport br;
  m.buildings = map::read_geojson_buildings(a.city, m.origin, bo, &br);
  lines.push_back("buildings " + a.city + ": " + geojson_report(br));
  return m;
}

int run_derive(DeriveArgs a) {
  if (a.driving_side == "right") {
    a.options.driving_side = trench::DrivingSide::Right;
  } else if (a.driving_side == "left") {
    a.options.driving_side = trench::DrivingSide::Left;
  } else {
    throw std::invalid_argument("--driving-side must be right or left");
  }
  if (!(a.default_height_m > 0.0 && std::isfinite(a.default_height_m)))
    throw std::invalid_argument("--default-height must be > 0 m");
  if (const std::string why = a.options.validate(); !why.empty()) throw std::invalid_argument(why);
  std::vector<std::string> lines;
  const map::CityMap city = load_city(a, lines);
  if (city.segments.empty()) throw std::runtime_error("the map has no road segment to derive sections for");
  trench::DeriveSummary sum;
  const trench::SectionSet set = trench::derive_sections(city, a.options, &sum);
  trench::write_sections_geojson(set, a.out);
  if (!a.quiet) {
    for (const auto& l : lines) std::fprintf(stderr, "trench derive: %s\n", l.c_str());
    std::fprintf(stderr, "trench derive: %s\n", sum.to_string().c_str());
    const double guessed = sum.sections > 0 ? 100.0 * static_cast<double>(sum.sections_height_guessed) /
                                                  static_cast<double>(sum.sections)
                                            : 0.0;
    std::fprintf(
        stderr,
        "trench derive: %lld sections on %lld of %lld segments, %lld (%.1f %%) on guessed heights; "
        "median W %.1f m, median H %.1f m; wrote %s\n",
        static_cast<long long>(sum.sections),
        static_cast<long long>(sum.segments - sum.segments_skipped_short - sum.segments_without_section),
        static_cast<long long>(sum.segments), static_cast<long long>(sum.sections_height_guessed), guessed,
        sum.width_median_m, sum.height_median_m, a.out.c_str());
  }
  return 0;
}

std::function<int()> add_derive(CLI::App& trench_app) {
  auto args = std::make_shared<DeriveArgs>();
  trench::DeriveOptions& o = args->options;
  CLI::App* s = trench_app.add_subcommand(
      "derive", "Street sections (W, H, P) from the map's buildings, by profiles across each road segment");
  s->add_option(
       "--city", args->city,
       "OpenStreetMap file (.osm, .osm.pbf: roads and buildings) or buildings GeoJSON (needs --roads)")
      ->required()
      ->check(CLI::ExistingFile);
  s->add_option("--roads", args->roads,
                "Roads for a buildings GeoJSON --city: OpenStreetMap file or roads GeoJSON (urbantoll sim's)")
      ->check(CLI::ExistingFile);
  s->add_option("--out", args->out, "Sections GeoJSON to write (docs/urban-trench.md)")->required();
  s->add_option("--antenna-height", o.antenna_height_m, "Antenna height above the road [m]")
      ->capture_default_str();
  s->add_option("--spacing", o.profile_spacing_m, "Profile spacing along a segment [m]")
      ->capture_default_str();
  s->add_option("--max-distance", o.max_facade_distance_m,
                "Facade search distance from the centre line; beyond: open side [m]")
      ->capture_default_str();
  s->add_option("--min-length", o.min_section_length_m, "Shortest section a split may leave [m]")
      ->capture_default_str();
  s->add_option("--width-change", o.width_change_m, "Split where the median W changes by more [m]")
      ->capture_default_str();
  s->add_option("--height-change", o.height_change_m,
                "Split where a side's median height changes by more [m]")
      ->capture_default_str();
  s->add_option("--lane-width", o.lane_width_m, "Lane width when a segment has lanes but no width [m]")
      ->capture_default_str();
  s->add_option("--driving-side", args->driving_side, "Traffic keeps right or left")->capture_default_str();
  s->add_option("--default-height", args->default_height_m,
                "Building height when the map gives none (marked height_guessed) [m]")
      ->capture_default_str();
  s->add_flag("--keep-open", o.keep_open_sections, "Also write sections with no facade on either side");
  s->add_flag("--quiet", args->quiet, "No report on stderr");
  return [args] { return run_derive(*args); };
}

}  // namespace

std::function<int()> add_trench_command(CLI::App& app, const std::vector<TrenchSubcommand>& more) {
  CLI::App* t = app.add_subcommand("trench", "Urban Trench street sections (docs/urban-trench.md)");
  t->require_subcommand(1);
  auto runners = std::make_shared<std::map<std::string, std::function<int()>>>();
  const auto add = [&](const TrenchSubcommand& adder) {
    std::function<int()> run = adder(*t);
    const auto all = static_cast<const CLI::App*>(t)->get_subcommands([](const CLI::App*) { return true; });
    if (all.empty()) throw std::logic_error("a trench subcommand adder added no subcommand");
    (*runners)[all.back()->get_name()] = std::move(run);
  };
  add(add_derive);
  for (const auto& adder : more) add(adder);
  return [t, runners] {
    for (const auto* sub : t->get_subcommands()) return runners->at(sub->get_name())();
    return 1;  // unreachable: require_subcommand(1)
  };
}

}  // namespace urbantoll::cli
