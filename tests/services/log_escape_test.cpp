// Ids from the network are quoted in logs: no byte of them may start a new line or drive a terminal.
#include "common/log_escape.hpp"

#include <gtest/gtest.h>

namespace urbantoll::service {
namespace {

TEST(LogEscape, PrintableAsciiIsKept) { EXPECT_EQ(log_escape("veh-0001:a.b_c"), "veh-0001:a.b_c"); }

TEST(LogEscape, ControlBytesBecomeHex) {
  EXPECT_EQ(log_escape("veh\nINFO forged"), "veh\\x0aINFO forged");
  EXPECT_EQ(log_escape("\x1b[31mred\x1b[0m"), "\\x1b[31mred\\x1b[0m");
  EXPECT_EQ(log_escape(std::string("a\0b", 3)), "a\\x00b");
  EXPECT_EQ(log_escape("\r\t\x7f"), "\\x0d\\x09\\x7f");
}

TEST(LogEscape, BackslashAndNonAsciiAreUnambiguous) {
  EXPECT_EQ(log_escape("a\\x0a"), "a\\\\x0a");  // a literal "\x0a" is not a newline's escape
  EXPECT_EQ(log_escape("\xc3\xa9"), "\\xc3\\xa9");
}

TEST(LogEscape, NoOutputByteIsAControlByte) {
  std::string all;
  for (int c = 0; c < 256; ++c) all.push_back(static_cast<char>(c));
  for (const char c : log_escape(all)) {
    const auto u = static_cast<unsigned char>(c);
    EXPECT_TRUE(u >= 0x20 && u < 0x7f) << static_cast<int>(u);
  }
}

}  // namespace
}  // namespace urbantoll::service
