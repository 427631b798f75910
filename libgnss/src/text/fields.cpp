// Slow paths of the shared field parser (exponents, long mantissas) and the whitespace tokens of
// line formats such as smartLoc, all through std::from_chars: no iostreams, no allocation.
#include "fields.hpp"

namespace urbantoll::gnss::text {
namespace detail {

bool valid_exponent(const char* p, const char* e) {
  if (*p != 'D' && *p != 'd' && *p != 'E' && *p != 'e') return false;
  ++p;
  if (p < e && (*p == '+' || *p == '-')) ++p;
  if (p == e) return false;
  for (; p < e; ++p) {
    if (digit(*p) >= 10U) return false;
  }
  return true;
}

FieldStatus parse_real_slow(const char* p, const char* e, double& out) {
  // A RINEX real is at most 19-22 characters; anything much longer is not a number we write.
  constexpr std::size_t kMaxChars = 40;
  if (static_cast<std::size_t>(e - p) > kMaxChars) return FieldStatus::Bad;
  // std::from_chars wants no '+' and no Fortran 'D': copy with those two rewritten.
  char buf[kMaxChars];
  std::size_t n = 0;
  if (*p == '+') ++p;
  for (; p < e; ++p) buf[n++] = (*p == 'D' || *p == 'd' || *p == 'E') ? 'e' : *p;
  double v = 0.0;
  const auto [end, ec] = std::from_chars(buf, buf + n, v, std::chars_format::general);
  if (ec != std::errc{} || end != buf + n || !std::isfinite(v)) return FieldStatus::Bad;
  out = v;
  return FieldStatus::Ok;
}

}  // namespace detail

int split_tokens(std::string_view line, std::string_view* tokens, int cap) {
  const auto separator = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  int n = 0;
  std::size_t i = 0;
  while (i < line.size() && n < cap) {
    while (i < line.size() && separator(line[i])) ++i;
    if (i >= line.size()) break;
    std::size_t j = i;
    while (j < line.size() && !separator(line[j])) ++j;
    tokens[n++] = line.substr(i, j - i);
    i = j;
  }
  return n;
}

bool parse_token(std::string_view token, double& out) {
  const char* b = token.data();
  const char* e = b + token.size();
  const auto r = std::from_chars(b, e, out);
  return r.ec == std::errc() && r.ptr == e && std::isfinite(out);
}

}  // namespace urbantoll::gnss::text
