// The shared line reader's slow paths: opening, refilling and growing the one streaming buffer,
// and the last line of the input (unterminated, DOS end-of-file marker).
#include "line_reader.hpp"

#include <cerrno>
#include <utility>

#include "gnss/core/error.hpp"

namespace urbantoll::gnss::text {
namespace {

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

}  // namespace

LineReader::LineReader(const std::filesystem::path& path, LineRules rules)
    : name_(path.string()),
      rules_(rules),
      buffer_(std::make_unique_for_overwrite<char[]>(kBufferBytes)),
      capacity_(kBufferBytes) {
  data_ = buffer_.get();
  file_.reset(std::fopen(path.c_str(), "rb"));
  if (!file_) throw ParseError(name_, 0, std::string("cannot open file: ") + std::strerror(errno));
}

LineReader::LineReader(std::string_view text, std::string name, LineRules rules)
    : name_(std::move(name)), rules_(rules), data_(text.data()), end_(text.size()), eof_(true) {}

LineReader::~LineReader() = default;

bool LineReader::next_slow(std::string_view& line) {
  while (!eof_) {
    refill();
    if (next_in_buffer(line)) return true;
  }
  return last_line(line);
}

bool LineReader::last_line(std::string_view& line) {
  if (begin_ == end_) return false;
  const std::string_view rest(data_ + begin_, end_ - begin_);
  consumed_ += rest.size();
  begin_ = end_;
  if (rules_.dos_eof_marker && rest == "\x1a") return false;
  ++line_;
  if (rules_.reject_unterminated_last_line) {
    throw ParseError(name_, line_, "file truncated: last line has no end-of-line");
  }
  line = rest;
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  return true;
}

void LineReader::refill() {
  const std::size_t pending = end_ - begin_;
  if (rules_.max_line_bytes != 0 && pending >= rules_.max_line_bytes) {
    throw ParseError(name_, line_ + 1,
                     "line longer than " + std::to_string(rules_.max_line_bytes >> 10) + " KiB");
  }
  if (pending == capacity_) {  // one line fills the whole buffer: grow it (no limit set)
    auto bigger = std::make_unique_for_overwrite<char[]>(2 * capacity_);
    std::memcpy(bigger.get(), data_ + begin_, pending);
    buffer_ = std::move(bigger);
    capacity_ *= 2;
  } else if (begin_ > 0) {
    std::memmove(buffer_.get(), buffer_.get() + begin_, pending);
  }
  data_ = buffer_.get();
  begin_ = 0;
  end_ = pending;
  const std::size_t n = std::fread(buffer_.get() + end_, 1, capacity_ - end_, file_.get());
  if (n == 0) {
    if (std::ferror(file_.get()) != 0) throw ParseError(name_, line_ + 1, "read error");
    eof_ = true;
  }
  end_ += n;
}

}  // namespace urbantoll::gnss::text
