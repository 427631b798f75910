// Strict RINEX 2.x / 3.0x navigation reader: header (ionosphere, leap seconds) and broadcast
// records of every system, converted to SI units and GPST; any malformed line is a ParseError.
#include "gnss/rinex/nav_reader.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "../text/fields.hpp"
#include "../text/line_reader.hpp"
#include "gnss/core/error.hpp"

namespace urbantoll::gnss {
namespace {

using text::column;
using text::FieldStatus;
using text::is_blank;
using text::rest_of;
using text::trim;

/// Navigation files: a last line without end-of-line is read like any other, no length limit.
constexpr text::LineRules kNavLineRules{};

/// Fortran D/E reals and I fields.
FieldStatus parse_real(std::string_view field, double& out) {
  return text::parse_real(field, out, text::Exponent::Allowed);
}

constexpr double kSecondsPerWeek = 604800.0;
constexpr double kSecondsPerDay = 86400.0;
constexpr double kMetresPerKm = 1000.0;
constexpr int kGstWeekOffset = 1024;  // GST week 0 = GPS week 1024
constexpr std::size_t kFieldWidth = 19;
constexpr std::size_t kMaxRecordLines = 8;  // epoch line + up to 7 broadcast-orbit lines

/// The numbers of one record as written: row 0 = the clock fields of the epoch line (3 used),
/// rows 1.. = broadcast-orbit lines; line_no[r] = file line of row r (for error messages).
struct RawRecord {
  char letter = 'G';
  int prn = 0;
  CivilTime epoch;
  std::array<std::array<double, 4>, kMaxRecordLines> v{};
  std::array<long, kMaxRecordLines> line_no{};
};

std::string quoted(std::string_view s) {
  std::string q;
  q.reserve(s.size() + 2);
  q.push_back('\'');
  q.append(s);
  q.push_back('\'');
  return q;
}

bool leap_year(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(int year, int month) {
  static constexpr std::array<int, 12> kDays{31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return month == 2 && leap_year(year) ? 29 : kDays[static_cast<std::size_t>(month - 1)];
}

class NavParser {
 public:
  explicit NavParser(text::LineReader& in) : in_(in) {}

  NavFileContents parse() {
    parse_version_line();
    parse_header();
    parse_records();
    return std::move(out_);
  }

 private:
  // ---- lines and errors ----------------------------------------------------------------
  bool next_line() {
    if (!in_.next(line_)) return false;
    line_no_ = in_.line_number();
    return true;
  }

  [[noreturn]] void fail(const std::string& what) const { throw ParseError(in_.name(), line_no_, what); }
  [[noreturn]] void fail_at(long line, const std::string& what) const {
    throw ParseError(in_.name(), line, what);
  }

  bool v3() const { return version_centi_ >= 300; }

  /// Real field of the current line; blank = 0; malformed = ParseError.
  double real_at(std::size_t col, std::size_t width) const {
    double v = 0.0;
    const std::string_view f = column(line_, col, width);
    if (parse_real(f, v) == FieldStatus::Bad) {
      fail("bad number " + quoted(f) + " in columns " + std::to_string(col + 1) + "-" +
           std::to_string(col + width));
    }
    return v;
  }

  /// Integer field of the current line; blank is an error unless blank_ok (then 0).
  int int_at(std::size_t col, std::size_t width, const char* what, bool blank_ok = false) const {
    int v = 0;
    const std::string_view f = column(line_, col, width);
    const FieldStatus r = text::parse_integer(f, v);
    if (r == FieldStatus::Bad || (r == FieldStatus::Blank && !blank_ok)) {
      fail(std::string("bad ") + what + " " + quoted(f) + " in columns " + std::to_string(col + 1) + "-" +
           std::to_string(col + width));
    }
    return v;
  }

  void require_blank_from(std::size_t col) const {
    if (!is_blank(rest_of(line_, col))) {
      fail("unexpected text " + quoted(trim(rest_of(line_, col))) + " after column " + std::to_string(col));
    }
  }

  void require_space_at(std::size_t col) const {
    if (col < line_.size() && line_[col] != ' ') {
      fail("expected a blank in column " + std::to_string(col + 1) + ", found " +
           quoted(line_.substr(col, 1)));
    }
  }

  /// A number that the format defines as an integer (health, week, flags), written as a real.
  int integral(double v, long line, const char* what) const {
    const double r = std::nearbyint(v);
    if (!(std::fabs(v) < 1e9) || std::fabs(v - r) > 1e-6) {
      fail_at(line, std::string(what) + " is not an integer: " + std::to_string(v));
    }
    return static_cast<int>(r);
  }

  int non_negative_integral(double v, long line, const char* what) const {
    const int i = integral(v, line, what);
    if (i < 0) fail_at(line, std::string(what) + " is negative: " + std::to_string(i));
    return i;
  }

  // ---- header --------------------------------------------------------------------------
  void parse_version_line() {
    if (!next_line()) fail("empty file: missing RINEX VERSION / TYPE");
    if (trim(rest_of(line_, 60)) != "RINEX VERSION / TYPE") {
      fail("first line is not a RINEX VERSION / TYPE header line");
    }
    double version = 0.0;
    const std::string_view vf = column(line_, 0, 9);
    if (parse_real(vf, version) != FieldStatus::Ok) fail("bad RINEX version " + quoted(vf));
    version_centi_ = static_cast<int>(std::lround(version * 100.0));
    // Later 3.0x revisions could change record layouts (3.05 added a GLONASS line): refuse them.
    const bool known =
        (version_centi_ >= 200 && version_centi_ <= 212) || (version_centi_ >= 300 && version_centi_ <= 305);
    if (!known)
      fail("unsupported RINEX version " + std::string(trim(vf)) + " (2.00-2.12 and 3.00-3.05 are read)");
    const char type = line_.size() > 20 ? line_[20] : ' ';
    if (type == 'M') fail("meteorological RINEX file, not a navigation file");
    if (type == 'O') fail("observation RINEX file, not a navigation file");
    char system = ' ';
    if (!v3()) {
      switch (type) {
        case 'N':
          system = 'G';
          break;
        case 'G':
          system = 'R';
          break;
        case 'H':
          system = 'S';
          break;
        default:
          fail("unsupported RINEX 2 file type " + quoted(std::string_view(&type, 1)));
      }
    } else {
      if (type != 'N') fail("unsupported RINEX 3 file type " + quoted(std::string_view(&type, 1)));
      system = line_.size() > 40 ? line_[40] : ' ';
      if (system == ' ') system = 'G';  // RINEX: blank system = GPS
      if (std::string_view("GRECJSIM").find(system) == std::string_view::npos) {
        fail("unknown satellite system letter " + quoted(std::string_view(&system, 1)) + " in column 41");
      }
    }
    out_.summary.version = version;
    out_.summary.file_type = type;
    out_.summary.system = system;
  }

  void read_klobuchar_values(std::size_t first_col, std::array<double, 4>& dst) const {
    for (std::size_t i = 0; i < 4; ++i) dst[i] = real_at(first_col + 12 * i, 12);
  }

  void parse_header() {
    bool gps_alpha = false, gps_beta = false, bds_alpha = false, bds_beta = false;
    while (next_line()) {
      const std::string_view label = trim(rest_of(line_, 60));
      if (label == "END OF HEADER") {
        if (gps_alpha != gps_beta) fail("GPS ionosphere alpha and beta must both be given");
        if (bds_alpha != bds_beta) fail("BeiDou ionosphere alpha and beta must both be given");
        out_.gps_klobuchar.valid = gps_alpha && gps_beta;
        out_.beidou_klobuchar.valid = bds_alpha && bds_beta;
        return;
      }
      if (label == "RINEX VERSION / TYPE") fail("second RINEX VERSION / TYPE line");
      if (label == "ION ALPHA") {
        read_klobuchar_values(2, out_.gps_klobuchar.alpha);
        gps_alpha = true;
      } else if (label == "ION BETA") {
        read_klobuchar_values(2, out_.gps_klobuchar.beta);
        gps_beta = true;
      } else if (label == "IONOSPHERIC CORR") {
        const std::string_view kind = trim(column(line_, 0, 4));
        std::array<double, 4> values{};
        read_klobuchar_values(5, values);
        if (kind == "GPSA") {
          out_.gps_klobuchar.alpha = values;
          gps_alpha = true;
        } else if (kind == "GPSB") {
          out_.gps_klobuchar.beta = values;
          gps_beta = true;
        } else if (kind == "BDSA") {
          out_.beidou_klobuchar.alpha = values;
          bds_alpha = true;
        } else if (kind == "BDSB") {
          out_.beidou_klobuchar.beta = values;
          bds_beta = true;
        } else if (kind != "GAL" && kind != "QZSA" && kind != "QZSB" && kind != "IRNA" && kind != "IRNB") {
          fail("unknown ionospheric correction type " + quoted(kind));
        }
        // GAL (NeQuick), QZSS and IRNSS coefficients are not used by the positioning.
      } else if (label == "LEAP SECONDS") {
        parse_leap_seconds();
      }
      // Other labels (COMMENT, PGM / RUN BY / DATE, DELTA-UTC, TIME SYSTEM CORR, ...) carry
      // nothing the positioning uses.
    }
    fail("missing END OF HEADER");
  }

  void parse_leap_seconds() {
    int leap = int_at(0, 6, "leap seconds");
    if (v3()) {  // validated, not used
      static_cast<void>(int_at(6, 6, "future leap seconds", true));
      static_cast<void>(int_at(12, 6, "leap second week", true));
      static_cast<void>(int_at(18, 6, "leap second day", true));
    }
    const std::string_view scale = trim(column(line_, 24, 3));
    if (!scale.empty() && scale != "GPS" && scale != "BDS") {
      fail("unknown leap second time system " + quoted(scale));
    }
    // A BeiDou file (or the "BDS" identifier of 3.04+) counts leap seconds since the BDT epoch:
    // BDT - UTC. GPS - UTC has been >= 14 s since BDT exists, BDT - UTC is still far below.
    const bool bdt = scale == "BDS" || (v3() && out_.summary.system == 'C' && scale.empty() && leap < 14);
    if (bdt) leap -= static_cast<int>(kBdtMinusGpst_s);
    if (leap < 0 || leap > 99) fail("implausible leap seconds " + std::to_string(leap));
    out_.leap_seconds = leap;
  }

  // ---- records ---------------------------------------------------------------------------
  CivilTime checked_civil(int year, int month, int day, int hour, int minute, double second) const {
    if (year < 1980 || year > 2200) fail("year " + std::to_string(year) + " out of range");
    if (month < 1 || month > 12) fail("month " + std::to_string(month) + " out of range");
    if (day < 1 || day > days_in_month(year, month)) fail("day " + std::to_string(day) + " out of range");
    if (hour < 0 || hour > 23) fail("hour " + std::to_string(hour) + " out of range");
    if (minute < 0 || minute > 59) fail("minute " + std::to_string(minute) + " out of range");
    if (!(second >= 0.0 && second < 61.0)) fail("second " + std::to_string(second) + " out of range");
    return CivilTime{year, month, day, hour, minute, second};
  }

  /// Parses the current line as a record start. Returns the number of broadcast-orbit lines.
  std::size_t parse_epoch_line(RawRecord& r) const {
    r = RawRecord{};
    r.line_no[0] = line_no_;
    std::size_t first_field = 0;
    if (v3()) {
      // A1,I2.2,1X,I4,5(1X,I2.2),3D19.12
      r.letter = line_[0];
      if (r.letter == ' ') fail("expected a record start, found a continuation line");
      if (std::string_view("GRECJSI").find(r.letter) == std::string_view::npos) {
        fail("unknown satellite system letter " + quoted(std::string_view(&r.letter, 1)));
      }
      if (line_.size() < 23) fail("record start line too short (" + std::to_string(line_.size()) + " chars)");
      for (const std::size_t c : std::array<std::size_t, 6>{3, 8, 11, 14, 17, 20}) require_space_at(c);
      r.prn = int_at(1, 2, "satellite number");
      const int year = int_at(4, 4, "year");
      const int month = int_at(9, 2, "month");
      const int day = int_at(12, 2, "day");
      const int hour = int_at(15, 2, "hour");
      const int minute = int_at(18, 2, "minute");
      const int second = int_at(21, 2, "second");
      r.epoch = checked_civil(year, month, day, hour, minute, second);
      first_field = 23;
    } else {
      // I2,1X,I2.2,1X,I2,1X,I2,1X,I2,1X,I2,F5.1,3D19.12
      r.letter = out_.summary.system;
      if (is_blank(column(line_, 0, 2))) fail("expected a record start, found a continuation line");
      if (line_.size() < 22) fail("record start line too short (" + std::to_string(line_.size()) + " chars)");
      for (const std::size_t c : std::array<std::size_t, 5>{2, 5, 8, 11, 14}) require_space_at(c);
      r.prn = int_at(0, 2, "satellite number");
      const int yy = int_at(3, 2, "year");
      const int month = int_at(6, 2, "month");
      const int day = int_at(9, 2, "day");
      const int hour = int_at(12, 2, "hour");
      const int minute = int_at(15, 2, "minute");
      const double second = real_at(17, 5);
      if (yy < 0) fail("negative year");
      r.epoch = checked_civil(yy >= 80 ? 1900 + yy : 2000 + yy, month, day, hour, minute, second);
      first_field = 22;
    }
    if (r.prn < 1 || r.prn > kMaxPrn) fail("satellite number " + std::to_string(r.prn) + " out of range");
    for (std::size_t i = 0; i < 3; ++i) r.v[0][i] = real_at(first_field + kFieldWidth * i, kFieldWidth);
    require_blank_from(first_field + 3 * kFieldWidth);

    switch (r.letter) {
      case 'G':
      case 'E':
      case 'C':
      case 'J':
      case 'I':
        return 7;
      case 'R':
        return version_centi_ >= 305 ? 4 : 3;  // RINEX 3.05 adds BROADCAST ORBIT - 4
      default:
        return 3;  // 'S'
    }
  }

  void read_orbit_lines(RawRecord& r, std::size_t count) {
    const std::size_t indent = v3() ? 4 : 3;
    const std::string sat = std::string(1, r.letter) + std::to_string(r.prn);
    for (std::size_t k = 1; k <= count; ++k) {
      if (!next_line()) {
        fail("truncated record " + sat + ": file ends after " + std::to_string(k - 1) + " of " +
             std::to_string(count) + " broadcast-orbit lines");
      }
      if (line_.size() <= indent || !is_blank(line_.substr(0, indent))) {
        fail("truncated record " + sat + ": broadcast-orbit line " + std::to_string(k) + " of " +
             std::to_string(count) + " expected");
      }
      if (is_blank(line_)) fail("blank line inside record " + sat);
      r.line_no[k] = line_no_;
      for (std::size_t i = 0; i < 4; ++i) r.v[k][i] = real_at(indent + kFieldWidth * i, kFieldWidth);
      require_blank_from(indent + 4 * kFieldWidth);
    }
  }

  void parse_records() {
    RawRecord r;
    while (next_line()) {
      if (is_blank(line_)) continue;  // blank lines between records carry nothing
      const std::size_t lines = parse_epoch_line(r);
      read_orbit_lines(r, lines);
      switch (r.letter) {
        case 'G':
          out_.kepler.push_back(kepler(r, GnssSystem::Gps));
          break;
        case 'J':
          out_.kepler.push_back(kepler(r, GnssSystem::Qzss));
          break;
        case 'E':
          out_.kepler.push_back(kepler(r, GnssSystem::Galileo));
          break;
        case 'C':
          out_.kepler.push_back(kepler(r, GnssSystem::Beidou));
          break;
        case 'R':
          out_.glonass.push_back(glonass(r));
          break;
        default:
          ++out_.summary.ignored_records;
          break;  // SBAS, IRNSS: parsed, not used
      }
    }
    out_.summary.kepler_records = out_.kepler.size();
    out_.summary.glonass_records = out_.glonass.size();
  }

  KeplerEphemeris kepler(const RawRecord& r, GnssSystem sys) const {
    const auto& v = r.v;
    KeplerEphemeris k;
    k.sat = SatId{sys, static_cast<std::uint8_t>(r.prn)};
    // toc: GPST for GPS/QZSS, GST (steered to GPST) for Galileo, BDT for BeiDou.
    k.toc = GpsTime::from_civil(r.epoch);
    if (sys == GnssSystem::Beidou) k.toc = k.toc - kBdtMinusGpst_s;
    k.af0_s = v[0][0];
    k.af1_sps = v[0][1];
    k.af2_sps2 = v[0][2];
    k.iode = v[1][0];
    k.crs_m = v[1][1];
    k.delta_n_radps = v[1][2];
    k.m0_rad = v[1][3];
    k.cuc_rad = v[2][0];
    k.e = v[2][1];
    k.cus_rad = v[2][2];
    k.sqrt_a_sqrtm = v[2][3];
    k.toe_sow = v[3][0];
    k.cic_rad = v[3][1];
    k.omega0_rad = v[3][2];
    k.cis_rad = v[3][3];
    k.i0_rad = v[4][0];
    k.crc_m = v[4][1];
    k.omega_rad = v[4][2];
    k.omega_dot_radps = v[4][3];
    k.idot_radps = v[5][0];
    k.accuracy_m = v[6][0];
    k.tgd_s[0] = v[6][2];
    k.transmission_sow = v[7][0];

    if (!(k.sqrt_a_sqrtm > 0.0)) fail_at(r.line_no[2], "sqrt(A) must be positive");
    if (!(k.e >= 0.0 && k.e < 1.0)) fail_at(r.line_no[2], "eccentricity out of [0, 1)");
    if (!(k.toe_sow >= 0.0 && k.toe_sow < kSecondsPerWeek)) fail_at(r.line_no[3], "toe out of [0, 604800) s");

    const int raw_health = non_negative_integral(v[6][1], r.line_no[6], "SV health");
    const int week_field = non_negative_integral(v[5][2], r.line_no[5], "week number");
    GpsTime toe;
    switch (sys) {
      case GnssSystem::Galileo:
        // RINEX 3 writes the Galileo week aligned to the GPS week (GST week + 1024).
        toe = gps_from_gst_week_tow(week_field - kGstWeekOffset, k.toe_sow);
        k.data_sources = non_negative_integral(v[5][1], r.line_no[5], "Galileo data sources");
        k.tgd_s[1] = v[6][3];
        {
          const bool fnav = (k.data_sources & 0x2) != 0 && (k.data_sources & 0x5) == 0;
          k.health = raw_health & (fnav ? 0x38 : 0x07);  // F/NAV: E5a DVS+HS; I/NAV: E1-B DVS+HS
        }
        break;
      case GnssSystem::Beidou:
        toe = gps_from_bdt_week_tow(week_field, k.toe_sow);
        k.health = raw_health;  // SatH1
        k.tgd_s[1] = v[6][3];
        k.iodc = v[7][1];  // AODC
        break;
      default:  // GPS, QZSS: continuous GPS week
        toe = GpsTime::from_week_tow(week_field, k.toe_sow);
        k.health = raw_health;
        k.iodc = v[6][3];
        if (sys == GnssSystem::Qzss) {
          // RINEX 3 QZSS: fit interval flag (0 = 2 hours, 1 = longer, unspecified).
          k.fit_interval_h = v[7][1] == 0.0 ? 2.0 : 0.0;
        } else {
          k.fit_interval_h = v[7][1];
        }
        break;
    }
    // Week rollover / truncated weeks: toe must lie within half a week of toc. Allow a shift of
    // +-1 week (toe and toc on both sides of a week boundary) plus whole 1024-week eras.
    const double shift_weeks = std::round((k.toc - toe) / kSecondsPerWeek);
    if (!(std::fabs(shift_weeks) < 1e6)) fail_at(r.line_no[5], "week number inconsistent with toc");
    const auto n = static_cast<long long>(shift_weeks);
    const long long era_rest = ((n % 1024) + 1024) % 1024;
    if (era_rest != 0 && era_rest != 1 && era_rest != 1023) {
      fail_at(r.line_no[5], "week number " + std::to_string(week_field) + " inconsistent with toc " +
                                k.toc.to_iso() + " (off by " + std::to_string(n) + " weeks)");
    }
    k.toe = toe + static_cast<double>(n) * kSecondsPerWeek;
    switch (sys) {
      case GnssSystem::Galileo:
        k.week = k.toe.week() - kGstWeekOffset;
        break;
      case GnssSystem::Beidou:
        k.week = (k.toe + kBdtMinusGpst_s).week() - kBdtWeekOffset;
        break;
      default:
        k.week = k.toe.week();
        break;
    }
    return k;
  }

  GlonassEphemeris glonass(const RawRecord& r) const {
    const auto& v = r.v;
    GlonassEphemeris g;
    g.sat = SatId{GnssSystem::Glonass, static_cast<std::uint8_t>(r.prn)};
    g.toe = gps_from_utc(r.epoch);  // RINEX GLONASS epochs are UTC
    g.tau_n_s = -v[0][0];           // RINEX stores -TauN
    g.gamma_n = v[0][1];
    double tk = v[0][2];
    if (v3()) tk -= kSecondsPerDay * std::floor(tk / kSecondsPerDay);  // seconds of the UTC week
    g.frame_time_s = tk;
    g.position_m = Eigen::Vector3d(v[1][0], v[2][0], v[3][0]) * kMetresPerKm;
    g.velocity_mps = Eigen::Vector3d(v[1][1], v[2][1], v[3][1]) * kMetresPerKm;
    g.acceleration_mps2 = Eigen::Vector3d(v[1][2], v[2][2], v[3][2]) * kMetresPerKm;
    g.health = non_negative_integral(v[1][3], r.line_no[1], "GLONASS health");
    int k = integral(v[2][3], r.line_no[2], "GLONASS frequency number");
    if (k >= 249 && k <= 255) k -= 256;  // written as an unsigned byte by some IGS merges
    if (k < -7 || k > 13)
      fail_at(r.line_no[2], "GLONASS frequency number " + std::to_string(k) + " out of range");
    g.frequency_number = k;
    g.age_days = non_negative_integral(v[3][3], r.line_no[3], "GLONASS age of information");
    return g;
  }

  text::LineReader& in_;
  long line_no_ = 0;
  std::string_view line_;
  int version_centi_ = 0;
  NavFileContents out_;
};

void commit(const NavFileContents& c, NavStore& store) {
  for (const auto& k : c.kepler) store.add(k);
  for (const auto& g : c.glonass) store.add(g);
  if (c.gps_klobuchar.valid) store.gps_klobuchar = c.gps_klobuchar;
  if (c.beidou_klobuchar.valid) store.beidou_klobuchar = c.beidou_klobuchar;
  if (c.leap_seconds >= 0) store.leap_seconds = c.leap_seconds;
}

}  // namespace

NavFileContents parse_rinex_nav(std::string_view text, const std::string& source_name) {
  text::LineReader in(text, source_name, kNavLineRules);
  return NavParser(in).parse();
}

NavFileContents parse_rinex_nav_file(const std::filesystem::path& file) {
  text::LineReader in(file, kNavLineRules);
  return NavParser(in).parse();
}

std::optional<double> parse_rinex_real(std::string_view field) {
  double v = 0.0;
  if (parse_real(field, v) == FieldStatus::Bad) return std::nullopt;
  return v;
}

NavFileSummary read_rinex_nav(const std::filesystem::path& file, NavStore& store) {
  const NavFileContents c = parse_rinex_nav_file(file);
  commit(c, store);
  return c.summary;
}

NavFileSummary read_rinex_nav_text(std::string_view text, const std::string& source_name, NavStore& store) {
  const NavFileContents c = parse_rinex_nav(text, source_name);
  commit(c, store);
  return c.summary;
}

}  // namespace urbantoll::gnss
