// Parsing of a scene's parameter list ("20,30,400") into numbers, with errors that name the
// scene, the offending parameter and the valid scene names.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace urbantoll::sim {

/// Comma-separated numbers; empty text gives an empty list. Throws std::invalid_argument
/// (message from scene_error) for a non-numeric or non-finite item or more than max_count items.
std::vector<double> parse_scene_params(std::string_view scene, std::string_view text, std::size_t max_count);

/// "scene 'NAME': WHAT; valid scenes: ..." as a std::invalid_argument.
[[noreturn]] void scene_error(std::string_view name, const std::string& what);

}  // namespace urbantoll::sim
