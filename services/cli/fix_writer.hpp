// Writes fixes as CSV (the documented column contract) or GeoJSON points, to a file or stdout.
// One row / feature per input epoch; an epoch without a fix keeps its row with empty coordinates.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "gnss/solver/position_engine.hpp"

namespace urbantoll::cli {

class FixWriter {
 public:
  /// path "-" = CSV on stdout; *.geojson / *.json = GeoJSON; anything else = CSV. vehicle_column:
  /// several vehicles in one file (solve on a folder): a trailing `vehicle` column / property.
  explicit FixWriter(const std::string& path, bool vehicle_column = false);
  ~FixWriter();
  FixWriter(const FixWriter&) = delete;
  FixWriter& operator=(const FixWriter&) = delete;

  /// Names the road segments of map-aided fixes (gnss's RoadMatch::key -> "<way>:<k>").
  using SegmentNames = std::function<std::string_view(std::uint32_t key)>;
  void set_segment_names(SegmentNames names) { segment_names_ = std::move(names); }

  void write(const gnss::Fix& fix, std::string_view vehicle = {});
  /// Completes the file (GeoJSON closing brackets) and reports write errors as exceptions.
  void close();

 private:
  struct Closer {
    void operator()(std::FILE* f) const;
  };
  std::unique_ptr<std::FILE, Closer> file_;
  bool vehicle_column_ = false;
  bool geojson_ = false;
  bool first_ = true;
  bool closed_ = false;
  bool is_stdout_ = false;
  std::string path_;
  SegmentNames segment_names_;
};

/// The CSV header line (without newline).
const char* fix_csv_header();

}  // namespace urbantoll::cli
