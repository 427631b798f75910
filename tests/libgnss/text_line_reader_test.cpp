// The shared text layer of the readers: line reader (file and memory, "\n" / "\r\n", last line,
// rules, line numbers, lines longer than the buffer) and the fixed-column/token field parser.
#include <gtest/gtest.h>

#include <charconv>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "../../libgnss/src/text/fields.hpp"
#include "../../libgnss/src/text/line_reader.hpp"
#include "gnss/core/error.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using text::Exponent;
using text::FieldStatus;
using text::LineReader;
using text::LineRules;

std::vector<std::string> all_lines(LineReader& in) {
  std::vector<std::string> out;
  std::string_view line;
  while (in.next(line)) out.emplace_back(line);
  return out;
}

std::vector<std::string> memory_lines(const std::string& text, LineRules rules = {}) {
  LineReader in(text, "mem", rules);
  return all_lines(in);
}

std::vector<std::string> file_lines(const std::string& text, LineRules rules = {}) {
  const test::TempFile f(text);
  LineReader in(f.path(), rules);
  return all_lines(in);
}

TEST(TextLineReader, LineEndsAndLastLineSameForFileAndMemory) {
  using V = std::vector<std::string>;
  for (const auto& [text, expected] : {std::pair<std::string, V>{"a\nb\n", {"a", "b"}},
                                       {"a\r\nb\r\n", {"a", "b"}},
                                       {"a\r\nb", {"a", "b"}},
                                       {"a\nb\r", {"a", "b"}},
                                       {"\n\n", {"", ""}},
                                       {"x\r\r\n", {"x\r"}},
                                       {"", {}}}) {
    EXPECT_EQ(memory_lines(text), expected) << text;
    EXPECT_EQ(file_lines(text), expected) << text;
  }
}

TEST(TextLineReader, LineNumbersAndBytes) {
  const std::string text = "one\r\ntwo\nthree";
  LineReader in(text, "mem", {});
  std::string_view line;
  EXPECT_EQ(in.line_number(), 0);
  ASSERT_TRUE(in.next(line));
  EXPECT_EQ(in.line_number(), 1);
  EXPECT_EQ(in.consumed(), 5u);
  ASSERT_TRUE(in.next(line));
  ASSERT_TRUE(in.next(line));
  EXPECT_EQ(line, "three");
  EXPECT_EQ(in.line_number(), 3);
  EXPECT_EQ(in.consumed(), text.size());
  EXPECT_FALSE(in.next(line));
}

TEST(TextLineReader, RulesForTheLastLine) {
  const LineRules strict{.reject_unterminated_last_line = true, .dos_eof_marker = true};
  EXPECT_EQ(file_lines("a\n\x1a", strict), std::vector<std::string>{"a"});
  EXPECT_EQ(memory_lines("a\n\x1a"), (std::vector<std::string>{"a", "\x1a"}));
  try {
    (void)file_lines("a\nb", strict);
    FAIL() << "unterminated last line accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);
  }
}

TEST(TextLineReader, LongLinesGrowTheBufferOrHitTheLimit) {
  const std::string big(3u << 20, 'x');
  EXPECT_EQ(file_lines("a\n" + big + "\nb\n"), (std::vector<std::string>{"a", big, "b"}));
  try {
    (void)file_lines("a\n" + big + "\n", {.max_line_bytes = 64u << 10});
    FAIL() << "over-long line accepted";
  } catch (const ParseError& e) {
    EXPECT_EQ(e.line(), 2);
  }
  EXPECT_THROW(LineReader("/nonexistent/dir/x.txt", {}), ParseError);
}

TEST(TextFields, RealsIntegersAndBlanks) {
  double v = 1.0;
  EXPECT_EQ(text::parse_real("      ", v, Exponent::Allowed), FieldStatus::Blank);
  EXPECT_EQ(v, 0.0);
  EXPECT_EQ(text::parse_real(" -.123456789012D+03", v, Exponent::Allowed), FieldStatus::Ok);
  EXPECT_EQ(v, -123.456789012);
  EXPECT_EQ(text::parse_real("1.5d-2", v, Exponent::Allowed), FieldStatus::Ok);
  EXPECT_EQ(v, 0.015);
  EXPECT_EQ(text::parse_real("+2E1", v, Exponent::Allowed), FieldStatus::Ok);
  EXPECT_EQ(v, 20.0);
  EXPECT_EQ(text::parse_real("1.5D-2", v, Exponent::Forbidden), FieldStatus::Bad);
  for (const char* bad : {"1D", "1D+", ".", "-", "1 2", "1..2", "1.2.", "1D400", "Q-01", "1e5x"}) {
    EXPECT_EQ(text::parse_real(bad, v, Exponent::Allowed), FieldStatus::Bad) << bad;
  }
  int i = 7;
  EXPECT_EQ(text::parse_integer("   ", i), FieldStatus::Blank);
  EXPECT_EQ(i, 0);
  EXPECT_EQ(text::parse_integer(" -42", i), FieldStatus::Ok);
  EXPECT_EQ(i, -42);
  EXPECT_EQ(text::parse_integer("1234567890", i), FieldStatus::Bad);
  EXPECT_EQ(text::parse_integer("4 2", i), FieldStatus::Bad);
}

TEST(TextFields, FastPathIsBitIdenticalToFromChars) {
  std::mt19937_64 rng(42);
  for (int k = 0; k < 200000; ++k) {
    const int frac = static_cast<int>(rng() % 8);
    const auto mantissa =
        static_cast<long long>(rng() % 1000000000000000ULL) / (1 + static_cast<long long>(rng() % 1000));
    std::string s = std::to_string(mantissa);
    if (frac > 0 && static_cast<int>(s.size()) > frac)
      s.insert(s.size() - static_cast<std::size_t>(frac), ".");
    if (rng() % 2 != 0) s = "-" + s;
    double expected = 0.0;
    std::from_chars(s.data(), s.data() + s.size(), expected);
    double v = 0.0;
    ASSERT_EQ(text::parse_real(s, v, Exponent::Forbidden), FieldStatus::Ok) << s;
    ASSERT_EQ(v, expected) << s;
  }
}

TEST(TextFields, WhitespaceTokens) {
  std::string_view t[4];
  EXPECT_EQ(text::split_tokens(" a\tbb  c\r", t, 4), 3);
  EXPECT_EQ(t[1], "bb");
  EXPECT_EQ(t[2], "c");
  EXPECT_EQ(text::split_tokens("a b c d e", t, 4), 4);
  double v = 0.0;
  EXPECT_TRUE(text::parse_token("1.5e3", v));
  EXPECT_EQ(v, 1500.0);
  EXPECT_FALSE(text::parse_token("+1", v));
  EXPECT_FALSE(text::parse_token("inf", v));
  EXPECT_FALSE(text::parse_token("12x4", v));
}

}  // namespace
}  // namespace urbantoll::gnss
