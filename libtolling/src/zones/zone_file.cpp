// Reading a zones file: JSON with located errors, the format from the content (GeoJSON or the
// Berlin LEZ ring list), ids assigned and features of one id merged into one zone.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "geos_context.hpp"
#include "zone_checks.hpp"
#include "zone_readers.hpp"

namespace urbantoll::zones {

namespace detail {

nlohmann::json parse_json(const std::string& text, const std::string& source_name) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    const std::size_t byte = std::min<std::size_t>(e.byte == 0 ? 1 : e.byte, text.size() + 1);
    const std::size_t before = byte - 1;  // characters before the offending one
    const auto line =
        1 + std::count(text.begin(), text.begin() + static_cast<long>(std::min(before, text.size())), '\n');
    const std::size_t last_nl = before == 0 ? std::string::npos : text.rfind('\n', before - 1);
    const std::size_t column = last_nl == std::string::npos ? before + 1 : before - last_nl;
    throw ZoneError(source_name + ":" + std::to_string(line) + ":" + std::to_string(column) +
                    ": not JSON: " + e.what());
  }
}

std::string pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

}  // namespace detail

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ZoneError(path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

/// The id of a file whose features name none: its stem, lower case, '_' and ' ' -> '-'.
std::string stem_id(const std::string& source_name) {
  std::string stem = std::filesystem::path(source_name).stem().string();
  for (char& c : stem) {
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    if (c == '_' || c == ' ') c = '-';
  }
  return stem.empty() ? "zone" : stem;
}

std::vector<Zone> merge_by_id(std::vector<detail::RawFeature>& features, const std::string& source_name,
                              const ZoneLoadOptions& options) {
  const bool any_id =
      std::any_of(features.begin(), features.end(), [](const auto& f) { return !f.id.empty(); });
  std::vector<Zone> zones;
  for (std::size_t i = 0; i < features.size(); ++i) {
    detail::RawFeature& f = features[i];
    std::string id = f.id;
    if (!options.zone_id.empty())
      id = options.zone_id;
    else if (!any_id)
      id = stem_id(source_name);
    else if (id.empty())
      id = "zone-" + std::to_string(i);
    auto it = std::find_if(zones.begin(), zones.end(), [&](const Zone& z) { return z.id == id; });
    if (it == zones.end()) {
      Zone zone;
      zone.id = id;
      zone.name = !options.zone_id.empty() ? (options.zone_name.empty() ? id : options.zone_name)
                                           : (any_id && !f.name.empty() ? f.name : id);
      zone.properties_json = f.properties_json;
      zones.push_back(std::move(zone));
      it = zones.end() - 1;
    }
    for (auto& p : f.polygons) it->polygons.push_back(std::move(p));
  }
  return zones;
}

}  // namespace

ZoneSet ZoneSet::load(const std::string& path) { return load(path, ZoneLoadOptions{}); }

ZoneSet ZoneSet::load(const std::string& path, const ZoneLoadOptions& options) {
  return parse(read_file(path), path, options);
}

ZoneSet ZoneSet::parse(const std::string& text, const std::string& source_name) {
  return parse(text, source_name, ZoneLoadOptions{});
}

ZoneSet ZoneSet::parse(const std::string& text, const std::string& source_name,
                       const ZoneLoadOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw ZoneError(source_name + ": " + why);
  const nlohmann::json root = detail::parse_json(text, source_name);
  std::vector<detail::RawFeature> features = root.is_array() ? detail::read_ring_list(root, source_name)
                                                             : detail::read_geojson_zones(root, source_name);
  std::size_t polygons = 0;
  const detail::GeosContext geos;
  for (const auto& f : features) {
    for (std::size_t p = 0; p < f.polygons.size(); ++p) {
      detail::check_polygon(geos, f.polygons[p],
                            source_name + ": " + f.pointer + " polygon " + std::to_string(p));
    }
    polygons += f.polygons.size();
  }
  if (polygons == 0) throw ZoneError(source_name + ": no zone polygon in the file");
  try {
    return ZoneSet(merge_by_id(features, source_name, options));
  } catch (const ZoneError& e) {
    throw ZoneError(source_name + ": " + e.what());
  }
}

}  // namespace urbantoll::zones
