// Lenient parsing of OSM/GeoJSON tag values: metres ("12", "12.5", "12 m", "7,5m"), counts
// ("2") and storey counts ("3", "2.5"). Anything else (feet, ranges, lists) is rejected.
#pragma once

#include <optional>
#include <string_view>

namespace urbantoll::map {

/// A positive finite length in metres, with an optional "m" unit; nullopt otherwise.
std::optional<double> parse_metres(std::string_view text);
/// A positive integer (lanes); nullopt otherwise.
std::optional<int> parse_count(std::string_view text);
/// A non-negative finite number of storeys; nullopt otherwise.
std::optional<double> parse_levels(std::string_view text);

}  // namespace urbantoll::map
