// Parsing of scene parameter lists and the scene errors that list the valid names.
#include "scene_params.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "scene.hpp"

namespace urbantoll::sim {

void scene_error(std::string_view name, const std::string& what) {
  std::string msg = "scene '" + std::string(name) + "': " + what + "; valid scenes:";
  for (const auto& n : scene_names()) msg += " " + n;
  throw std::invalid_argument(msg);
}

std::vector<double> parse_scene_params(std::string_view scene, std::string_view text, std::size_t max_count) {
  std::vector<double> out;
  if (text.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    std::string_view item =
        text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    double v = 0.0;
    const auto [ptr, err] = std::from_chars(item.data(), item.data() + item.size(), v);
    if (item.empty() || err != std::errc{} || ptr != item.data() + item.size() || !std::isfinite(v)) {
      scene_error(scene, "parameter " + std::to_string(out.size() + 1) + " ('" + std::string(item) +
                             "') is not a number");
    }
    out.push_back(v);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (out.size() > max_count) {
    scene_error(scene, std::to_string(out.size()) + " parameters, at most " + std::to_string(max_count));
  }
  return out;
}

}  // namespace urbantoll::sim
