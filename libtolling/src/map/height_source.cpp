// Names of map::HeightSource values.
#include "tolling/map/height_source.hpp"

namespace urbantoll::map {

std::string_view to_string(HeightSource source) {
  switch (source) {
    case HeightSource::TagHeight:
      return "tag_height";
    case HeightSource::BuildingLevels:
      return "building_levels";
    case HeightSource::CityDefault:
      return "city_default";
    case HeightSource::Scene:
      return "scene";
  }
  return "city_default";
}

std::optional<HeightSource> height_source_from_string(std::string_view name) {
  for (auto s : {HeightSource::TagHeight, HeightSource::BuildingLevels, HeightSource::CityDefault,
                 HeightSource::Scene}) {
    if (to_string(s) == name) return s;
  }
  return std::nullopt;
}

}  // namespace urbantoll::map
