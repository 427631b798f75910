// Reader for the smartLoc text format (TU Chemnitz): `pseudorange3` lines with pre-corrected
// pseudoranges and satellite positions, grouped into epochs by time stamp; odometry kept aside.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "gnss/obs/observation.hpp"

namespace urbantoll::gnss {

namespace text {
class LineReader;  // the line reader of every text format (libgnss/src/text)
}

struct OdometrySample {
  double stamp_s = 0.0;
  double speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
};

class SmartLocReader {
 public:
  /// Opens the file; throws ParseError if it cannot be opened.
  explicit SmartLocReader(const std::filesystem::path& file);
  ~SmartLocReader();
  SmartLocReader(const SmartLocReader&) = delete;
  SmartLocReader& operator=(const SmartLocReader&) = delete;

  /// Next epoch (all pseudorange3 lines sharing a time stamp). False at end of file.
  /// Throws ParseError naming file and line on malformed lines or time going backwards.
  bool next(ObsEpoch& out);
  long line_number() const { return line_; }
  std::uint64_t bytes_read() const { return bytes_; }
  std::size_t odometry_count() const { return odometry_count_; }
  const OdometrySample& last_odometry() const { return odometry_; }

 private:
  bool read_line();
  void parse_pseudorange(SatObservation& obs, double& stamp);

  std::string path_;
  std::unique_ptr<text::LineReader> in_;
  std::string_view line_text_;  // the current line, valid until the next read_line()
  bool have_pending_ = false;   // line_text_ holds a pseudorange line of the next epoch
  bool eof_ = false;
  long line_ = 0;
  std::uint64_t bytes_ = 0;
  double last_stamp_ = -1e300;
  std::size_t odometry_count_ = 0;
  OdometrySample odometry_;
};

}  // namespace urbantoll::gnss
