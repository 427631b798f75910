// Fixed-column number parsing for RINEX records (Fortran I and F fields) without allocation.
// A field is blank, a well-formed number ([sign]digits[.digits] between spaces), or malformed.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <system_error>

#include "text_columns.hpp"

namespace urbantoll::gnss::rinex_detail {

using rinex_text::FieldStatus;

using rinex_text::column;
using rinex_text::is_blank;
using rinex_text::rest_of;
using rinex_text::trim;

/// Fixed-point decimal as written by Fortran F formats (no exponent). Blank: out = 0.
/// Up to 15 significant digits the result is exact to the last bit (mantissa / 10^k with both
/// operands exact is correctly rounded); longer numbers go through std::from_chars.
inline FieldStatus parse_fixed(std::string_view field, double& out) {
  const char* p = field.data();
  const char* e = p + field.size();
  while (p < e && *p == ' ') ++p;
  while (e > p && e[-1] == ' ') --e;
  out = 0.0;
  if (p == e) return FieldStatus::Blank;
  const char* const number_begin = p;
  bool negative = false;
  if (*p == '-' || *p == '+') {
    negative = *p == '-';
    ++p;
  }
  std::uint64_t mantissa = 0;
  int digits = 0;
  int fraction_digits = 0;
  bool dot = false;
  for (; p < e; ++p) {
    const auto d = static_cast<unsigned>(static_cast<unsigned char>(*p)) - static_cast<unsigned>('0');
    if (d < 10U) {
      if (digits < 19) mantissa = mantissa * 10U + d;
      ++digits;
      if (dot) ++fraction_digits;
    } else if (*p == '.' && !dot) {
      dot = true;
    } else {
      return FieldStatus::Bad;
    }
  }
  if (digits == 0) return FieldStatus::Bad;
  if (digits <= 15) {
    static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    const double v = static_cast<double>(mantissa) / kPow10[fraction_digits];
    out = negative ? -v : v;
    return FieldStatus::Ok;
  }
  // Rare long numbers: let the standard library round them (it accepts the same syntax minus '+').
  const char* q = *number_begin == '+' ? number_begin + 1 : number_begin;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(q, e, v, std::chars_format::fixed);
  if (ec != std::errc{} || end != e) return FieldStatus::Bad;
  out = v;
  return FieldStatus::Ok;
}

/// Integer field (Fortran I format), at most 9 digits. Blank: out = 0.
inline FieldStatus parse_int(std::string_view field, int& out) {
  const std::string_view s = trim(field);
  out = 0;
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
    const auto d = static_cast<unsigned>(static_cast<unsigned char>(s[i])) - static_cast<unsigned>('0');
    if (d >= 10U) return FieldStatus::Bad;
    v = v * 10 + static_cast<int>(d);
  }
  out = negative ? -v : v;
  return FieldStatus::Ok;
}

}  // namespace urbantoll::gnss::rinex_detail
