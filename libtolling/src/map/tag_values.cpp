// Lenient parsing of OSM/GeoJSON tag values (metres with an optional unit, counts, storeys).
#include "tolling/map/tag_values.hpp"

#include <charconv>
#include <cmath>
#include <string>

namespace urbantoll::map {

namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

// Parses a leading number (decimal comma accepted); returns the rest in `rest`.
std::optional<double> leading_number(std::string_view s, std::string_view& rest) {
  std::string buf(s);
  for (char& c : buf) {
    if (c == ',') c = '.';
  }
  double v = 0.0;
  const auto [ptr, err] = std::from_chars(buf.data(), buf.data() + buf.size(), v);
  if (err != std::errc{} || ptr == buf.data() || !std::isfinite(v)) return std::nullopt;
  rest = s.substr(static_cast<std::size_t>(ptr - buf.data()));
  return v;
}

}  // namespace

std::optional<double> parse_metres(std::string_view text) {
  std::string_view rest;
  const auto v = leading_number(trim(text), rest);
  if (!v || *v <= 0.0) return std::nullopt;
  rest = trim(rest);
  if (!rest.empty() && rest != "m") return std::nullopt;
  return v;
}

std::optional<int> parse_count(std::string_view text) {
  const std::string_view s = trim(text);
  int v = 0;
  const auto [ptr, err] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (err != std::errc{} || ptr != s.data() + s.size() || v <= 0) return std::nullopt;
  return v;
}

std::optional<double> parse_levels(std::string_view text) {
  std::string_view rest;
  const auto v = leading_number(trim(text), rest);
  if (!v || *v < 0.0 || !trim(rest).empty()) return std::nullopt;
  return v;
}

}  // namespace urbantoll::map
