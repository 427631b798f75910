#include "fix_writer.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "gnss/core/constants.hpp"

namespace urbantoll::cli {

using gnss::kRadToDeg;

const char* fix_csv_header() {
  return "week,tow,x,y,z,lat,lon,h,nsat,mode,status,hpl,vpl,nsat_in,excluded,gdop,hdop,vdop,clock_m,"
         "test,threshold,excluded_sats,nlos,corr_m,tpl_h,tpl_v,road,segment,along_m,lateral_m,road_margin";
}

void FixWriter::Closer::operator()(std::FILE* f) const {
  if (f && f != stdout) std::fclose(f);
}

FixWriter::FixWriter(const std::string& path, bool vehicle_column)
    : vehicle_column_(vehicle_column), path_(path) {
  if (path == "-") {
    file_.reset(stdout);
    is_stdout_ = true;
  } else {
    file_.reset(std::fopen(path.c_str(), "w"));
    if (!file_) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
    const auto ends = [&](const char* suffix) {
      const std::size_t n = std::strlen(suffix);
      return path.size() >= n && path.compare(path.size() - n, n, suffix) == 0;
    };
    geojson_ = ends(".geojson") || ends(".json");
  }
  if (geojson_)
    std::fputs("{\"type\":\"FeatureCollection\",\"features\":[\n", file_.get());
  else
    std::fprintf(file_.get(), "%s%s\n", fix_csv_header(), vehicle_column_ ? ",vehicle" : "");
}

FixWriter::~FixWriter() {
  try {
    close();
  } catch (...) {
    // destructor must not throw; close() explicitly to see errors
  }
}

namespace {

/// Builds one CSV line with std::to_chars (several times faster than printf for fixed decimals).
class Line {
 public:
  void fixed(double v, int decimals) {
    auto r = std::to_chars(pos_, end_, v, std::chars_format::fixed, decimals);
    pos_ = r.ec == std::errc() ? r.ptr : pos_;
    comma();
  }
  void integer(long v) {
    auto r = std::to_chars(pos_, end_, v);
    pos_ = r.ec == std::errc() ? r.ptr : pos_;
    comma();
  }
  void text(std::string_view t) {
    const std::size_t n = std::min<std::size_t>(t.size(), static_cast<std::size_t>(end_ - pos_));
    std::memcpy(pos_, t.data(), n);
    pos_ += n;
    comma();
  }
  void empty(int count) {
    for (int i = 0; i < count; ++i) comma();
  }
  /// Replaces the trailing comma with a newline and writes the line.
  void flush_to(std::FILE* f) {
    if (pos_ > buf_ && pos_[-1] == ',') --pos_;
    *pos_++ = '\n';
    std::fwrite(buf_, 1, static_cast<std::size_t>(pos_ - buf_), f);
    pos_ = buf_;
  }

 private:
  void comma() {
    if (pos_ < end_) *pos_++ = ',';
  }
  char buf_[2048];
  char* pos_ = buf_;
  char* end_ = buf_ + sizeof buf_ - 1;
};

}  // namespace

void FixWriter::write(const gnss::Fix& f, std::string_view vehicle) {
  std::FILE* out = file_.get();
  const bool pos = f.has_position();
  const bool checked = f.status == gnss::FixStatus::Valid || f.status == gnss::FixStatus::Excluded;
  double clock = 0.0;
  for (double c : f.clock_m) {
    if (c != 0.0) {
      clock = c;
      break;
    }
  }
  std::string excluded;
  for (const auto& s : f.excluded_sats) {
    if (!excluded.empty()) excluded.push_back(' ');
    excluded += s.to_string();
  }
  if (geojson_) {
    if (!pos) return;  // GeoJSON carries positions only
    std::fprintf(out,
                 "%s{\"type\":\"Feature\",\"geometry\":{\"type\":\"Point\",\"coordinates\":[%.9f,%.9f,%.3f]},"
                 "\"properties\":{\"week\":%d,\"tow\":%.3f,\"nsat\":%d,\"mode\":\"%s\",\"status\":\"%s\"",
                 first_ ? "" : ",\n", f.geodetic.lon_rad * kRadToDeg, f.geodetic.lat_rad * kRadToDeg,
                 f.geodetic.height_m, f.gps_time_valid ? f.time.week() : -1,
                 f.gps_time_valid ? f.time.tow_s() : f.stamp_s, f.satellites_used, gnss::to_string(f.mode),
                 gnss::to_string(f.status));
    if (checked) std::fprintf(out, ",\"hpl\":%.2f,\"vpl\":%.2f", f.hpl_m, f.vpl_m);
    if (f.road.state == gnss::RoadState::Matched && segment_names_) {
      const std::string_view seg = segment_names_(f.road.key);
      std::fprintf(out, ",\"segment\":\"%.*s\",\"along_m\":%.2f,\"lateral_m\":%.2f",
                   static_cast<int>(seg.size()), seg.data(), f.road.along_m, f.road.lateral_m);
    }
    std::fprintf(out, ",\"excluded\":\"%s\"", excluded.c_str());
    if (vehicle_column_)
      std::fprintf(out, ",\"vehicle\":\"%.*s\"", static_cast<int>(vehicle.size()), vehicle.data());
    std::fputs("}}", out);
    first_ = false;
    return;
  }
  Line l;
  if (f.gps_time_valid) {
    l.integer(f.time.week());
    l.fixed(f.time.tow_s(), 3);
  } else {
    l.empty(1);
    l.fixed(f.stamp_s, 6);
  }
  if (pos) {
    l.fixed(f.position_m.x(), 4);
    l.fixed(f.position_m.y(), 4);
    l.fixed(f.position_m.z(), 4);
    l.fixed(f.geodetic.lat_rad * kRadToDeg, 9);
    l.fixed(f.geodetic.lon_rad * kRadToDeg, 9);
    l.fixed(f.geodetic.height_m, 4);
  } else {
    l.empty(6);
  }
  l.integer(f.satellites_used);
  l.text(gnss::to_string(f.mode));
  l.text(gnss::to_string(f.status));
  if (checked) {
    l.fixed(f.hpl_m, 3);
    l.fixed(f.vpl_m, 3);
  } else {
    l.empty(2);
  }
  l.integer(f.satellites_in);
  l.integer(f.excluded);
  if (pos) {
    l.fixed(f.dops.gdop, 2);
    l.fixed(f.dops.hdop, 2);
    l.fixed(f.dops.vdop, 2);
    l.fixed(clock, 3);
    l.fixed(f.test_statistic, 3);
    if (std::isfinite(f.test_threshold))
      l.fixed(f.test_threshold, 3);
    else
      l.text("inf");
  } else {
    l.empty(6);
  }
  l.text(excluded);
  if (f.trench.state == gnss::TrenchState::Applied) {
    l.integer(f.trench.nlos + f.trench.blocked);
    l.fixed(f.trench.correction_m, 3);
    if (f.trench.hpl_m > 0.0) {
      l.fixed(f.trench.hpl_m, 3);
      l.fixed(f.trench.vpl_m, 3);
    } else {
      l.empty(2);
    }
  } else {
    l.empty(4);
  }
  if (f.road.state == gnss::RoadState::Off)
    l.empty(1);
  else
    l.text(gnss::to_string(f.road.state));
  if (f.road.state == gnss::RoadState::Matched && segment_names_) {
    l.text(segment_names_(f.road.key));
    l.fixed(f.road.along_m, 2);
    l.fixed(f.road.lateral_m, 2);
    if (std::isfinite(f.road.margin))
      l.fixed(f.road.margin, 3);
    else
      l.text("inf");
  } else {
    l.empty(4);
  }
  if (vehicle_column_) l.text(vehicle);
  l.flush_to(out);
}

void FixWriter::close() {
  if (closed_ || !file_) return;
  closed_ = true;
  if (geojson_) std::fputs("\n]}\n", file_.get());
  if (std::fflush(file_.get()) != 0 || std::ferror(file_.get()))
    throw std::runtime_error("write error on " + path_);
  if (!is_stdout_) {
    std::FILE* f = file_.release();
    if (std::fclose(f) != 0) throw std::runtime_error("write error on " + path_);
  }
}

}  // namespace urbantoll::cli
