// The Berlin LEZ zone format (Umweltzone project): a JSON array of rings, each an array of
// {"latitude", "longitude"} objects in degrees; an unclosed ring is closed (the format lists points).
#include <string>

#include "zone_checks.hpp"
#include "zone_readers.hpp"

namespace urbantoll::zones::detail {

namespace {

double number_member(const nlohmann::json& point, const char* key, const std::string& source,
                     const std::string& pointer) {
  const auto it = point.find(key);
  if (it == point.end() || !it->is_number()) {
    throw ZoneError(source + ": " + pointer + "/" + key + ": missing or not a number");
  }
  return it->get<double>();
}

}  // namespace

std::vector<RawFeature> read_ring_list(const nlohmann::json& root, const std::string& source_name) {
  RawFeature f;
  f.pointer = "/";
  for (std::size_t r = 0; r < root.size(); ++r) {
    // Appended: GCC 12 -O3 flags "/" + std::string with a false -Wrestrict.
    const std::string at = std::string("/").append(std::to_string(r));
    const nlohmann::json& points = root[r];
    if (!points.is_array()) throw ZoneError(source_name + ": " + at + ": ring is not an array of points");
    Zone::Ring ring;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const std::string pat = at + "/" + std::to_string(i);
      if (!points[i].is_object()) throw ZoneError(source_name + ": " + pat + ": point is not an object");
      ring.emplace_back(number_member(points[i], "longitude", source_name, pat),
                        number_member(points[i], "latitude", source_name, pat));
    }
    if (ring.size() >= 3 && ring.front() != ring.back()) ring.push_back(ring.front());
    check_ring(ring, source_name + ": " + at);
    f.polygons.push_back(Zone::Polygon{std::move(ring), {}});
  }
  std::vector<RawFeature> out;
  out.push_back(std::move(f));
  return out;
}

}  // namespace urbantoll::zones::detail
