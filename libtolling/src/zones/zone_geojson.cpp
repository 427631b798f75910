// GeoJSON zones: FeatureCollection / Feature / Polygon / MultiPolygon with holes, lon/lat degrees;
// every structural fault is reported with the source name and the JSON pointer where it lies.
#include <string>

#include "zone_checks.hpp"
#include "zone_readers.hpp"

namespace urbantoll::zones::detail {

namespace {

using nlohmann::json;

class GeoJsonZoneReader {
 public:
  explicit GeoJsonZoneReader(const std::string& source) : source_(source) {}

  std::vector<RawFeature> read(const json& root) {
    if (!root.is_object()) fail("", "top level is neither an object nor an array");
    const std::string type = type_of(root, "");
    if (type == "FeatureCollection") {
      const auto it = root.find("features");
      if (it == root.end() || !it->is_array()) fail("/features", "missing or not an array");
      for (std::size_t i = 0; i < it->size(); ++i) feature((*it)[i], "/features/" + std::to_string(i));
    } else if (type == "Feature") {
      feature(root, "");
    } else {
      RawFeature f;
      geometry(root, "", f);
      out_.push_back(std::move(f));
    }
    return std::move(out_);
  }

 private:
  [[noreturn]] void fail(const std::string& pointer, const std::string& what) const {
    throw ZoneError(source_ + ": " + (pointer.empty() ? "/" : pointer) + ": " + what);
  }

  std::string type_of(const json& j, const std::string& pointer) const {
    const auto it = j.find("type");
    if (it == j.end() || !it->is_string()) fail(pointer + "/type", "missing or not a string");
    return it->get<std::string>();
  }

  static std::string id_text(const json& v) {
    if (v.is_string()) return v.get<std::string>();
    if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
    return "";
  }

  void feature(const json& j, const std::string& pointer) {
    if (!j.is_object()) fail(pointer, "feature is not an object");
    if (type_of(j, pointer) != "Feature")
      fail(pointer + "/type", std::string("'").append(type_of(j, pointer)).append("' is not Feature"));
    RawFeature f;
    f.pointer = pointer.empty() ? "/" : pointer;
    const auto props = j.find("properties");
    if (props != j.end() && !props->is_null()) {
      if (!props->is_object()) fail(pointer + "/properties", "not an object");
      f.properties_json = props->dump();
      for (const char* key : {"id", "zone", "name"}) {
        if (const auto it = props->find(key); it != props->end() && f.id.empty()) f.id = id_text(*it);
      }
      for (const char* key : {"name", "nom"}) {
        if (const auto it = props->find(key); it != props->end() && it->is_string() && f.name.empty()) {
          f.name = it->get<std::string>();
        }
      }
    }
    if (const auto it = j.find("id"); it != j.end() && f.id.empty()) f.id = id_text(*it);
    const auto geom = j.find("geometry");
    if (geom == j.end() || geom->is_null()) fail(pointer + "/geometry", "missing (a zone needs a polygon)");
    geometry(*geom, pointer + "/geometry", f);
    out_.push_back(std::move(f));
  }

  void geometry(const json& g, const std::string& pointer, RawFeature& f) const {
    if (!g.is_object()) fail(pointer, "geometry is not an object");
    const std::string type = type_of(g, pointer);
    const auto coords = g.find("coordinates");
    if (coords == g.end() || !coords->is_array()) fail(pointer + "/coordinates", "missing or not an array");
    const std::string at = pointer + "/coordinates";
    if (type == "Polygon") {
      f.polygons.push_back(polygon(*coords, at));
    } else if (type == "MultiPolygon") {
      for (std::size_t i = 0; i < coords->size(); ++i) {
        f.polygons.push_back(polygon((*coords)[i], at + "/" + std::to_string(i)));
      }
      if (coords->empty()) fail(at, "empty MultiPolygon");
    } else {
      fail(pointer + "/type", "'" + type + "' is not Polygon or MultiPolygon");
    }
  }

  Zone::Polygon polygon(const json& rings, const std::string& pointer) const {
    if (!rings.is_array()) fail(pointer, "polygon is not an array of rings");
    if (rings.empty()) fail(pointer, "empty polygon (no ring)");
    Zone::Polygon p;
    for (std::size_t r = 0; r < rings.size(); ++r) {
      const std::string at = pointer + "/" + std::to_string(r);
      Zone::Ring ring = this->ring(rings[r], at);
      check_ring(ring, source_ + ": " + at);
      if (r == 0)
        p.outer = std::move(ring);
      else
        p.holes.push_back(std::move(ring));
    }
    return p;
  }

  Zone::Ring ring(const json& points, const std::string& pointer) const {
    if (!points.is_array()) fail(pointer, "ring is not an array of positions");
    Zone::Ring ring;
    ring.reserve(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      const json& pos = points[i];
      const std::string at = pointer + "/" + std::to_string(i);
      if (!pos.is_array() || pos.size() < 2 || pos.size() > 3) fail(at, "position is not [lon, lat(, alt)]");
      for (const json& c : pos) {
        if (!c.is_number()) fail(at, "coordinate is not a number");
      }
      ring.emplace_back(pos[0].get<double>(), pos[1].get<double>());
    }
    return ring;
  }

  std::string source_;
  std::vector<RawFeature> out_;
};

}  // namespace

std::vector<RawFeature> read_geojson_zones(const nlohmann::json& root, const std::string& source_name) {
  return GeoJsonZoneReader(source_name).read(root);
}

}  // namespace urbantoll::zones::detail
