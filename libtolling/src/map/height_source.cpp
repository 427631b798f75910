// Names of map::HeightSource values.
#include "tolling/map/height_source.hpp"

namespace urbantoll::map {

std::string_view to_string(HeightSource source) {
  switch (source) {
    case HeightSource::tag_height:
      return "tag_height";
    case HeightSource::building_levels:
      return "building_levels";
    case HeightSource::city_default:
      return "city_default";
    case HeightSource::scene:
      return "scene";
  }
  return "city_default";
}

std::optional<HeightSource> height_source_from_string(std::string_view name) {
  for (auto s : {HeightSource::tag_height, HeightSource::building_levels, HeightSource::city_default,
                 HeightSource::scene}) {
    if (to_string(s) == name) return s;
  }
  return std::nullopt;
}

}  // namespace urbantoll::map
