// Field parsing shared by the RINEX obs/nav and smartLoc readers, allocation-free: fixed-column
// Fortran I/F/D fields (blank, sign, D/d/E/e exponents, range) and whitespace-separated tokens.
#pragma once

#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <system_error>

namespace urbantoll::gnss::text {

/// Outcome of parsing one fixed-column field.
enum class FieldStatus : std::uint8_t { Blank, Ok, Bad };

/// Whether a real field may carry an exponent: Fortran F (obs) or D/E (nav) formats.
enum class Exponent : std::uint8_t { Forbidden, Allowed };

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

namespace detail {

inline unsigned digit(char c) {
  return static_cast<unsigned>(static_cast<unsigned char>(c)) - static_cast<unsigned>('0');
}

/// Exponent part "(D|d|E|e)[sign]digits" of [p, e) at p; false if malformed.
bool valid_exponent(const char* p, const char* e);

/// Slow path: long mantissas and exponents, rounded by std::from_chars. [p, e) is the trimmed
/// field; Bad if longer than 40 characters or not finite.
FieldStatus parse_real_slow(const char* p, const char* e, double& out);

}  // namespace detail

/// Real field: [sign]digits[.digits][exponent if allowed], spaces around. Blank: out = 0.
/// Up to 15 significant digits without exponent the result is computed exactly (mantissa / 10^k
/// with both operands exact is correctly rounded, like std::from_chars which handles the rest).
inline FieldStatus parse_real(std::string_view field, double& out, Exponent exponent) {
  const char* p = field.data();
  const char* e = p + field.size();
  while (p < e && *p == ' ') ++p;
  while (e > p && e[-1] == ' ') --e;
  out = 0.0;
  if (p == e) return FieldStatus::Blank;
  const char* const begin = p;
  const bool negative = *p == '-';
  if (*p == '-' || *p == '+') ++p;
  std::uint64_t mantissa = 0;
  int digits = 0;
  int fraction_digits = 0;
  bool dot = false;
  for (; p < e; ++p) {
    const unsigned d = detail::digit(*p);
    if (d < 10U) {
      if (digits < 19) mantissa = mantissa * 10U + d;
      ++digits;
      if (dot) ++fraction_digits;
    } else if (*p == '.' && !dot) {
      dot = true;
    } else {
      break;
    }
  }
  if (digits == 0) return FieldStatus::Bad;
  if (p < e && (exponent == Exponent::Forbidden || !detail::valid_exponent(p, e))) return FieldStatus::Bad;
  if (p == e && digits <= 15) {
    static constexpr double kPow10[] = {1e0, 1e1, 1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15};
    const double v = static_cast<double>(mantissa) / kPow10[fraction_digits];
    out = negative ? -v : v;
    return FieldStatus::Ok;
  }
  return detail::parse_real_slow(begin, e, out);
}

/// Integer field (Fortran I format): [sign]digits, at most 9 digits, spaces around. Blank: out = 0.
inline FieldStatus parse_integer(std::string_view field, int& out) {
  const std::string_view s = trim(field);
  out = 0;
  if (s.empty()) return FieldStatus::Blank;
  std::size_t i = 0;
  const bool negative = s[0] == '-';
  if (s[0] == '-' || s[0] == '+') i = 1;
  if (i == s.size() || s.size() - i > 9) return FieldStatus::Bad;
  int v = 0;
  for (; i < s.size(); ++i) {
    const unsigned d = detail::digit(s[i]);
    if (d >= 10U) return FieldStatus::Bad;
    v = v * 10 + static_cast<int>(d);
  }
  out = negative ? -v : v;
  return FieldStatus::Ok;
}

/// Splits a line into tokens separated by blanks, tabs or carriage returns; returns the number of
/// tokens stored (at most `cap`).
int split_tokens(std::string_view line, std::string_view* tokens, int cap);

/// A whole token as a finite decimal number (C locale, std::from_chars syntax: no '+').
bool parse_token(std::string_view token, double& out);

}  // namespace urbantoll::gnss::text
