// The street sections GeoJSON file (docs/urban-trench.md) with nlohmann-json: LineStrings in WGS-84
// (degrees) <-> SectionRecords in the set's local ENU frame (metres, radians). Every number is
// checked on reading; errors name the feature (1-based) and what is wrong.
#include "tolling/trench/street_sections.hpp"

#include <climits>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "tolling/map/local_frame.hpp"

namespace urbantoll::trench {

namespace {

using nlohmann::json;

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
constexpr double kMinLineLengthM = 1e-6;  // first and last points closer than this coincide

/// A number for a message: "12.5", "-2", "1e+07".
std::string num(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

/// An angle in [0, 2 pi).
double wrap_two_pi(double a) {
  const double w = std::fmod(a, 2.0 * std::numbers::pi);
  return w < 0.0 ? w + 2.0 * std::numbers::pi : w;
}

class SectionReader {
 public:
  SectionReader(const gnss::Geodetic* origin, SectionReadReport& report) : report_(report) {
    if (origin != nullptr) frame_.emplace(*origin);
  }

  SectionSet read(const json& root) {
    if (!root.is_object()) throw std::runtime_error("top level is not a JSON object");
    const auto type = root.find("type");
    if (type == root.end() || !type->is_string() || type->get<std::string>() != "FeatureCollection")
      throw std::runtime_error("top level is not a FeatureCollection");
    const auto features = root.find("features");
    if (features == root.end() || !features->is_array())
      throw std::runtime_error("FeatureCollection without a 'features' array");
    for (std::size_t i = 0; i < features->size(); ++i) {
      ++report_.features;
      feature((*features)[i], "feature " + std::to_string(i + 1));
    }
    set_.origin = frame_ ? frame_->origin() : gnss::Geodetic{};
    return std::move(set_);
  }

 private:
  // A number property; nullopt when absent (or null).
  static std::optional<double> number(const json& props, const char* key, const std::string& where) {
    const auto it = props.find(key);
    if (it == props.end() || it->is_null()) return std::nullopt;
    if (!it->is_number()) throw std::runtime_error(where + ": '" + key + "' is not a number");
    const double v = it->get<double>();
    if (!std::isfinite(v)) throw std::runtime_error(where + ": '" + key + "' is not finite");
    return v;
  }

  static double non_negative(const json& props, const char* key, double fallback, const std::string& where) {
    const double v = number(props, key, where).value_or(fallback);
    if (v < 0.0) throw std::runtime_error(where + ": '" + key + "' must be >= 0 (got " + num(v) + ")");
    return v;
  }

  static double fraction(const json& props, const char* key, double fallback, const std::string& where) {
    const double v = number(props, key, where).value_or(fallback);
    if (!(v >= 0.0 && v <= 1.0))
      throw std::runtime_error(where + ": '" + key + "' must be in [0, 1] (got " + num(v) + ")");
    return v;
  }

  void line(const json& f, SectionRecord& r, const std::string& where) {
    const auto g = f.find("geometry");
    if (g == f.end() || !g->is_object()) throw std::runtime_error(where + ": no geometry object");
    const auto type = g->find("type");
    if (type == g->end() || !type->is_string()) throw std::runtime_error(where + ": geometry without a type");
    if (type->get<std::string>() != "LineString")
      throw std::runtime_error(where + ": geometry is a " + type->get<std::string>() + ", not a LineString");
    const auto c = g->find("coordinates");
    if (c == g->end() || !c->is_array()) throw std::runtime_error(where + ": LineString without coordinates");
    if (c->size() < 2)
      throw std::runtime_error(where + ": LineString has " + std::to_string(c->size()) +
                               " point(s), needs at least 2");
    r.line_en_m.reserve(c->size());
    for (std::size_t i = 0; i < c->size(); ++i) {
      const json& pos = (*c)[i];
      if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number())
        throw std::runtime_error(where + ": point " + std::to_string(i + 1) + " is not [lon, lat]");
      const double lon = pos[0].get<double>(), lat = pos[1].get<double>();
      if (!(std::abs(lon) <= 180.0) || !(std::abs(lat) <= 90.0))
        throw std::runtime_error(where + ": point " + std::to_string(i + 1) +
                                 " is outside the lon/lat range");
      if (!frame_) frame_.emplace(gnss::Geodetic{lat * kDegToRad, lon * kDegToRad, 0.0});
      r.line_en_m.push_back(frame_->to_en(lat * kDegToRad, lon * kDegToRad));
    }
    if ((r.line_en_m.back() - r.line_en_m.front()).norm() <= kMinLineLengthM)
      throw std::runtime_error(where +
                               ": LineString needs at least 2 distinct points (its first and last coincide)");
  }

  void feature(const json& f, const std::string& where) {
    if (!f.is_object()) throw std::runtime_error(where + " is not an object");
    const auto type = f.find("type");
    if (type == f.end() || !type->is_string() || type->get<std::string>() != "Feature")
      throw std::runtime_error(where + ": type is not 'Feature'");
    const auto p = f.find("properties");
    if (p == f.end() || !p->is_object()) throw std::runtime_error(where + ": no 'properties' object");
    const json& props = *p;

    SectionRecord r;
    line(f, r, where);

    const auto seg = props.find("segment");
    if (seg == props.end() || !seg->is_string() || seg->get<std::string>().empty())
      throw std::runtime_error(where + ": missing or empty 'segment' (the road segment id)");
    r.segment = seg->get<std::string>();

    gnss::StreetSection& m = r.model;
    const auto w = number(props, "W", where);
    if (!w) throw std::runtime_error(where + ": missing 'W' (street width facade to facade, m)");
    if (!(*w > 0.0)) throw std::runtime_error(where + ": 'W' must be > 0 (got " + num(*w) + ")");
    m.width_m = *w;

    const auto h = number(props, "H", where);
    if (h && *h < 0.0) throw std::runtime_error(where + ": 'H' must be >= 0 (got " + num(*h) + ")");
    const auto hl = number(props, "H_left", where), hr = number(props, "H_right", where);
    if (!h && !(hl && hr))
      throw std::runtime_error(where +
                               ": missing 'H' (building height above the antenna, m; or both "
                               "'H_left' and 'H_right')");
    m.height_left_m = non_negative(props, "H_left", h.value_or(0.0), where);
    m.height_right_m = non_negative(props, "H_right", h.value_or(0.0), where);

    m.lateral_p = fraction(props, "P", 0.5, where);
    m.lateral_min_p = fraction(props, "P_min", 0.0, where);
    m.lateral_max_p = fraction(props, "P_max", 1.0, where);
    if (!(m.lateral_min_p <= m.lateral_p && m.lateral_p <= m.lateral_max_p))
      throw std::runtime_error(where + ": needs P_min <= P <= P_max (got " + num(m.lateral_min_p) + ", " +
                               num(m.lateral_p) + ", " + num(m.lateral_max_p) + ")");

    if (const auto az = number(props, "azimuth_deg", where)) {
      m.azimuth_rad = wrap_two_pi(*az * kDegToRad);
    } else {
      const Eigen::Vector2d d = r.line_en_m.back() - r.line_en_m.front();
      m.azimuth_rad = wrap_two_pi(std::atan2(d.x(), d.y()));
    }
    m.width_sigma_m = non_negative(props, "W_sigma", 0.0, where);
    m.height_sigma_m = non_negative(props, "H_sigma", 0.0, where);
    m.lateral_sigma_p = non_negative(props, "P_sigma", 0.0, where);
    m.azimuth_sigma_rad = non_negative(props, "azimuth_sigma_deg", 0.0, where) * kDegToRad;

    if (const auto g = props.find("height_guessed"); g != props.end() && !g->is_null()) {
      if (!g->is_boolean()) throw std::runtime_error(where + ": 'height_guessed' is not true/false");
      m.height_guessed = g->get<bool>();
    }
    if (const auto o = props.find("origin"); o != props.end() && !o->is_null()) {
      if (!o->is_string()) throw std::runtime_error(where + ": 'origin' is not a string");
      try {
        r.origin = section_origin_from_string(o->get<std::string>());
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(where + ": " + e.what());
      }
    }
    r.antenna_height_m = non_negative(props, "antenna_height_m", 1.5, where);
    if (const auto n = number(props, "passes", where)) {
      if (!(*n >= 0.0 && *n <= INT_MAX && *n == std::floor(*n)))
        throw std::runtime_error(where + ": 'passes' must be a whole number >= 0");
      r.passes = static_cast<int>(*n);
    }

    m.index = static_cast<std::uint32_t>(set_.sections.size());
    ++report_.sections;
    if (m.height_guessed) ++report_.guessed_height;
    set_.sections.push_back(std::move(r));
  }

  std::optional<map::LocalFrame> frame_;
  SectionReadReport& report_;
  SectionSet set_;
};

json lon_lat(const map::LocalFrame& frame, const Eigen::Vector2d& en) {
  const gnss::Geodetic g = frame.to_geodetic(en);
  return json::array({g.lon_rad * kRadToDeg, g.lat_rad * kRadToDeg});
}

}  // namespace

const char* to_string(SectionOrigin o) {
  switch (o) {
    case SectionOrigin::Truth:
      return "truth";
    case SectionOrigin::Derived:
      return "derived";
    case SectionOrigin::Learned:
      return "learned";
    case SectionOrigin::Manual:
      return "manual";
  }
  return "manual";
}

SectionOrigin section_origin_from_string(const std::string& s) {
  for (const SectionOrigin o :
       {SectionOrigin::Truth, SectionOrigin::Derived, SectionOrigin::Learned, SectionOrigin::Manual}) {
    if (s == to_string(o)) return o;
  }
  throw std::invalid_argument("unknown section origin '" + s + "' (truth, derived, learned or manual)");
}

SectionSet parse_sections_geojson(const std::string& text, const gnss::Geodetic* origin,
                                  SectionReadReport* report) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw std::runtime_error(std::string("sections GeoJSON: not valid JSON: ") + e.what());
  }
  SectionReadReport local;
  SectionReader reader(origin, local);
  SectionSet set;
  try {
    set = reader.read(root);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("sections GeoJSON: ") + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("sections GeoJSON: ") + e.what());
  }
  if (report != nullptr) *report = local;
  return set;
}

SectionSet read_sections_geojson(const std::string& path, const gnss::Geodetic* origin,
                                 SectionReadReport* report) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("'" + path + "': cannot open the sections file");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return parse_sections_geojson(text.str(), origin, report);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("'" + path + "': " + e.what());
  }
}

std::string sections_to_geojson(const SectionSet& set) {
  const map::LocalFrame frame(set.origin);
  json features = json::array();
  for (std::size_t i = 0; i < set.sections.size(); ++i) {
    const SectionRecord& r = set.sections[i];
    if (r.line_en_m.size() < 2)
      throw std::invalid_argument("sections GeoJSON: section " + std::to_string(i) + " (segment '" +
                                  r.segment + "') has fewer than 2 points");
    const gnss::StreetSection& m = r.model;
    json coords = json::array();
    for (const auto& p : r.line_en_m) coords.push_back(lon_lat(frame, p));
    features.push_back({{"type", "Feature"},
                        {"geometry", {{"type", "LineString"}, {"coordinates", std::move(coords)}}},
                        {"properties",
                         {{"segment", r.segment},
                          {"W", m.width_m},
                          {"H_left", m.height_left_m},
                          {"H_right", m.height_right_m},
                          {"P", m.lateral_p},
                          {"P_min", m.lateral_min_p},
                          {"P_max", m.lateral_max_p},
                          {"azimuth_deg", m.azimuth_rad * kRadToDeg},
                          {"W_sigma", m.width_sigma_m},
                          {"H_sigma", m.height_sigma_m},
                          {"P_sigma", m.lateral_sigma_p},
                          {"azimuth_sigma_deg", m.azimuth_sigma_rad * kRadToDeg},
                          {"height_guessed", m.height_guessed},
                          {"origin", to_string(r.origin)},
                          {"antenna_height_m", r.antenna_height_m},
                          {"passes", r.passes}}}});
  }
  const json root{{"type", "FeatureCollection"},
                  {"urbantoll_origin",
                   {{"lat_deg", set.origin.lat_rad * kRadToDeg},
                    {"lon_deg", set.origin.lon_rad * kRadToDeg},
                    {"height_m", set.origin.height_m}}},
                  {"features", std::move(features)}};
  return root.dump();
}

void write_sections_geojson(const SectionSet& set, const std::string& path) {
  const std::string text = sections_to_geojson(set);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error("sections GeoJSON: cannot write '" + path + "'");
  out << text << '\n';
  if (!out) throw std::runtime_error("sections GeoJSON: write to '" + path + "' failed");
}

}  // namespace urbantoll::trench
