// Text received from the network, made safe to quote in a log line: printable ASCII stays, every
// other byte (newline, escape, non-ASCII) becomes \xNN and a backslash \\, so no input forges a line.
#pragma once

#include <string>
#include <string_view>

namespace urbantoll::service {

inline std::string log_escape(std::string_view in) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(in.size());
  for (const char ch : in) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '\\') {
      out += "\\\\";
    } else if (c >= 0x20 && c < 0x7f) {
      out += ch;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 0xf];
    }
  }
  return out;
}

}  // namespace urbantoll::service
