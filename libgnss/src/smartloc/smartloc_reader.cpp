// smartLoc text reader: pseudorange3 lines grouped into epochs by time stamp, odom3 kept aside;
// tokens and numbers through the shared field parser (text/fields.hpp).
#include "gnss/smartloc/smartloc_reader.hpp"

#include <cmath>
#include <cstring>

#include "../text/fields.hpp"
#include "../text/line_reader.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/core/error.hpp"

namespace urbantoll::gnss {
namespace {

/// smartLoc lines are whitespace-separated tokens (shared tokenizer and number syntax).
int split_fields(std::string_view s, std::string_view* fields, int cap) {
  return text::split_tokens(s, fields, cap);
}
bool to_double(std::string_view f, double& out) { return text::parse_token(f, out); }

std::optional<GnssSystem> smartloc_system(int code) {
  switch (code) {
    case 1:
      return GnssSystem::Gps;
    case 2:
      return GnssSystem::Sbas;
    case 4:
      return GnssSystem::Glonass;
    case 8:
      return GnssSystem::Galileo;
    case 16:
      return GnssSystem::Qzss;
    case 32:
      return GnssSystem::Beidou;
    default:
      return std::nullopt;
  }
}

}  // namespace

SmartLocReader::SmartLocReader(const std::filesystem::path& file)
    : path_(file.string()), in_(std::make_unique<text::LineReader>(file, text::LineRules{})) {}

SmartLocReader::~SmartLocReader() = default;

bool SmartLocReader::read_line() {
  if (!in_->next(line_text_)) return false;
  line_ = in_->line_number();
  bytes_ = in_->consumed();
  return true;
}

void SmartLocReader::parse_pseudorange(SatObservation& obs, double& stamp) {
  std::string_view f[16];
  const int n = split_fields(line_text_, f, 16);
  if (n < 11) throw ParseError(path_, line_, "pseudorange3 line needs 11 fields, has " + std::to_string(n));
  double v[11];
  for (int k = 1; k < 11; ++k) {
    if (!to_double(f[k], v[k]))
      throw ParseError(path_, line_,
                       "bad number '" + std::string(f[k]) + "' in field " + std::to_string(k + 1));
  }
  stamp = v[1];
  const auto sys = smartloc_system(static_cast<int>(v[8]));
  if (!sys || v[8] != std::floor(v[8]))
    throw ParseError(path_, line_, "unknown satellite system code " + std::string(f[8]));
  if (v[7] != std::floor(v[7]) || v[7] < 1.0 || v[7] > 1000.0)
    throw ParseError(path_, line_, "satellite id must be a positive integer: " + std::string(f[7]));
  int prn = static_cast<int>(v[7]);
  if (*sys == GnssSystem::Glonass && prn > 300) prn -= 300;  // u-blox style GLONASS ids 301..
  if (*sys == GnssSystem::Sbas && prn > 100) prn -= 100;
  if (prn < 1 || prn > kMaxPrn)
    throw ParseError(path_, line_, "satellite id out of range: " + std::string(f[7]));
  obs = SatObservation{};
  obs.sat = SatId{*sys, static_cast<std::uint8_t>(prn)};
  obs.pseudorange_m = v[2];
  obs.range_variance_m2 = v[3];
  obs.has_sat_position = true;
  obs.corrected = true;
  obs.sat_position_m = Eigen::Vector3d(v[4], v[5], v[6]);
  obs.elevation_hint_rad = v[9] * kPi / 180.0;
  obs.cn0_dbhz = v[10];
}

bool SmartLocReader::next(ObsEpoch& out) {
  out = ObsEpoch{};
  out.gps_time_valid = false;
  bool started = false;
  double epoch_stamp = 0.0;
  for (;;) {
    if (!have_pending_) {
      if (eof_ || !read_line()) {
        eof_ = true;
        return started;
      }
    }
    have_pending_ = false;
    const std::size_t first = line_text_.find_first_not_of(" \t\r");
    if (first == std::string_view::npos) continue;  // blank line
    const std::string_view head = line_text_.substr(first);
    if (head.rfind("odom3", 0) == 0) {
      std::string_view f[16];
      const int n = split_fields(line_text_, f, 16);
      double t = 0, vx = 0, wz = 0;
      if (n < 8 || !to_double(f[1], t) || !to_double(f[2], vx) || !to_double(f[7], wz))
        throw ParseError(path_, line_, "malformed odom3 line");
      odometry_ = OdometrySample{t, vx, wz};
      ++odometry_count_;
      continue;
    }
    if (head.rfind("point3", 0) == 0) continue;  // ground truth lines belong to the _GT file
    if (head.rfind("pseudorange3", 0) != 0)
      throw ParseError(path_, line_, "unknown record type '" + std::string(head.substr(0, 16)) + "'");
    SatObservation obs;
    double stamp = 0;
    parse_pseudorange(obs, stamp);
    if (!started) {
      if (stamp < last_stamp_)
        throw ParseError(path_, line_,
                         "time stamp goes backwards (" + std::to_string(stamp) + " after " +
                             std::to_string(last_stamp_) + ")");
      started = true;
      epoch_stamp = stamp;
      last_stamp_ = stamp;
      out.stamp_s = stamp;
      out.time = GpsTime::from_seconds(0, stamp);
    } else if (stamp != epoch_stamp) {
      have_pending_ = true;  // first line of the next epoch
      return true;
    }
    bool duplicate = false;
    for (const auto& s : out.sats) duplicate = duplicate || s.sat == obs.sat;
    if (duplicate) throw ParseError(path_, line_, "satellite " + obs.sat.to_string() + " twice in one epoch");
    if (out.sats.full()) throw ParseError(path_, line_, "more than 64 satellites in one epoch");
    out.sats.push_back(obs);
  }
}

}  // namespace urbantoll::gnss
