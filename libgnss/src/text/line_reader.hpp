// One line reader for the text formats (RINEX obs/nav, smartLoc): lines as views into one buffer,
// streamed from a file or read in place from memory, "\n" and "\r\n" ends, 1-based line numbers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

namespace urbantoll::gnss::text {

/// Where the formats differ (each reader states its rules explicitly).
struct LineRules {
  /// A last line without end-of-line: accepted like any line, or a ParseError "file truncated"
  /// (RINEX obs: a cut file may end inside a number that would still parse).
  bool reject_unterminated_last_line = false;
  /// A lone trailing "\x1a" (DOS end-of-file marker, no end-of-line) ends the file silently.
  bool dos_eof_marker = false;
  /// Streaming only: when the buffer has to be refilled while this many bytes of an unfinished line
  /// are pending, ParseError "line longer than ..." (0: no limit; the buffer grows instead).
  std::size_t max_line_bytes = 0;
};

class LineReader {
 public:
  /// Streams the file; throws ParseError (line 0) if it cannot be opened.
  LineReader(const std::filesystem::path& path, LineRules rules);
  /// Reads `text` in place (it must outlive the reader); `name` is used in error messages.
  LineReader(std::string_view text, std::string name, LineRules rules);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// Next line without its "\n" / "\r\n", valid until the next call. False at end of input.
  bool next(std::string_view& line) { return next_in_buffer(line) || next_slow(line); }

  const std::string& name() const { return name_; }
  /// Number of the line last returned (1-based; 0 before the first).
  long line_number() const { return line_; }
  /// Bytes consumed so far, end-of-line characters included.
  std::uint64_t consumed() const { return consumed_; }

 private:
  struct FileCloser {
    void operator()(std::FILE* f) const { std::fclose(f); }
  };

  /// The next complete line already in the buffer, if any (the per-line fast path).
  bool next_in_buffer(std::string_view& line) {
    const char* start = data_ + begin_;
    const std::size_t pending = end_ - begin_;
    const void* nl = pending == 0 ? nullptr : std::memchr(start, '\n', pending);
    if (nl == nullptr) return false;
    auto len = static_cast<std::size_t>(static_cast<const char*>(nl) - start);
    begin_ += len + 1;
    consumed_ += len + 1;
    ++line_;
    if (len > 0 && start[len - 1] == '\r') --len;
    line = std::string_view(start, len);
    return true;
  }
  bool next_slow(std::string_view& line);
  bool last_line(std::string_view& line);
  void refill();

  std::string name_;
  LineRules rules_;
  std::unique_ptr<std::FILE, FileCloser> file_;
  std::unique_ptr<char[]> buffer_;  // streaming only
  std::size_t capacity_ = 0;
  const char* data_ = nullptr;  // buffer_ or the in-memory text
  std::size_t begin_ = 0;
  std::size_t end_ = 0;
  bool eof_ = false;
  long line_ = 0;
  std::uint64_t consumed_ = 0;
};

}  // namespace urbantoll::gnss::text
