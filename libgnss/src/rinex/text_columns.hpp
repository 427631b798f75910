// Fixed-column text access shared by the RINEX readers: a column range of a line (past the end
// reads as blank, so a trimmed line reads like a padded one), blank tests and trimming.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace urbantoll::gnss::rinex_text {

/// Outcome of parsing one fixed-column field (obs and nav readers alike).
enum class FieldStatus : std::uint8_t { Blank, Ok, Bad };

/// Columns [first, first + width) of a line (0-based); columns past the end of the line are blank.
inline std::string_view column(std::string_view line, std::size_t first, std::size_t width) {
  if (first >= line.size()) return {};
  return line.substr(first, width);
}

/// Everything from column `first` on (empty past the end of the line).
inline std::string_view rest_of(std::string_view line, std::size_t first) {
  return first >= line.size() ? std::string_view{} : line.substr(first);
}

inline bool is_blank(std::string_view s) {
  for (const char c : s) {
    if (c != ' ') return false;
  }
  return true;
}

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  return s;
}

}  // namespace urbantoll::gnss::rinex_text
