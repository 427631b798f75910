// Fixed-column fields of RINEX navigation files: Fortran reals with D or E exponents, integers.
// Allocation-free; a field is blank, well formed or malformed (the caller raises ParseError).
#pragma once

#include <cstddef>
#include <string_view>

#include "text_columns.hpp"

namespace urbantoll::gnss::nav_fields {

using rinex_text::FieldStatus;

using rinex_text::column;
using rinex_text::rest_of;
using rinex_text::trim;
inline bool blank(std::string_view s) { return rinex_text::is_blank(s); }

/// Fortran real ([sign]digits[.digits][(D|d|E|e)[sign]digits], spaces around). Blank: out = 0.
FieldStatus parse_real(std::string_view field, double& out);

/// Fortran integer ([sign]digits, at most 9 digits, spaces around). Blank: out = 0.
FieldStatus parse_integer(std::string_view field, int& out);

}  // namespace urbantoll::gnss::nav_fields
