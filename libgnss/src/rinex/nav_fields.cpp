// Fortran-style number fields of RINEX navigation files (D exponents) via std::from_chars.
// No iostreams, no allocation: a navigation file of thousands of records parses in milliseconds.
#include "nav_fields.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <system_error>

#include "gnss/rinex/nav_reader.hpp"

namespace urbantoll::gnss {
namespace nav_fields {
namespace {

constexpr bool is_digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

FieldStatus parse_real(std::string_view field, double& out) {
  out = 0.0;
  const std::string_view s = trim(field);
  if (s.empty()) return FieldStatus::Blank;
  // A RINEX real is at most 19-22 characters; anything much longer is not a number we write.
  constexpr std::size_t kMaxChars = 40;
  if (s.size() > kMaxChars) return FieldStatus::Bad;
  char buf[kMaxChars + 1];
  std::size_t n = 0;
  std::size_t i = 0;
  if (s[0] == '+' || s[0] == '-') {
    if (s[0] == '-') buf[n++] = '-';
    ++i;
  }
  int mantissa_digits = 0;
  bool dot = false;
  for (; i < s.size(); ++i) {
    const char c = s[i];
    if (is_digit(c)) {
      ++mantissa_digits;
      buf[n++] = c;
    } else if (c == '.' && !dot) {
      dot = true;
      buf[n++] = c;
    } else {
      break;
    }
  }
  if (mantissa_digits == 0) return FieldStatus::Bad;
  if (i < s.size()) {
    const char c = s[i];
    if (c != 'D' && c != 'd' && c != 'E' && c != 'e') return FieldStatus::Bad;
    buf[n++] = 'e';
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) buf[n++] = s[i++];
    int exponent_digits = 0;
    for (; i < s.size(); ++i) {
      if (!is_digit(s[i])) return FieldStatus::Bad;
      buf[n++] = s[i];
      ++exponent_digits;
    }
    if (exponent_digits == 0) return FieldStatus::Bad;
  }
  double v = 0.0;
  const auto [end, ec] = std::from_chars(buf, buf + n, v, std::chars_format::general);
  if (ec != std::errc{} || end != buf + n || !std::isfinite(v)) return FieldStatus::Bad;
  out = v;
  return FieldStatus::Ok;
}

FieldStatus parse_integer(std::string_view field, int& out) {
  out = 0;
  const std::string_view s = trim(field);
  if (s.empty()) return FieldStatus::Blank;
  std::size_t i = 0;
  bool negative = false;
  if (s[0] == '-' || s[0] == '+') {
    negative = s[0] == '-';
    i = 1;
  }
  if (i == s.size() || s.size() - i > 9) return FieldStatus::Bad;
  int v = 0;
  for (; i < s.size(); ++i) {
    if (!is_digit(s[i])) return FieldStatus::Bad;
    v = v * 10 + (s[i] - '0');
  }
  out = negative ? -v : v;
  return FieldStatus::Ok;
}

}  // namespace nav_fields

std::optional<double> parse_rinex_real(std::string_view field) {
  double v = 0.0;
  if (nav_fields::parse_real(field, v) == nav_fields::FieldStatus::Bad) return std::nullopt;
  return v;
}

}  // namespace urbantoll::gnss
