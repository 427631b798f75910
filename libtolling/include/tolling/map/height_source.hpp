// Names of map::HeightSource values as written in GeoJSON and reports ("tag_height",
// "building_levels", "city_default", "scene").
#pragma once

#include <optional>
#include <string_view>

#include "tolling/map/city_map.hpp"

namespace urbantoll::map {

std::string_view to_string(HeightSource source);
std::optional<HeightSource> height_source_from_string(std::string_view name);

}  // namespace urbantoll::map
