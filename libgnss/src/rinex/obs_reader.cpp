// Streaming RINEX 2.10/2.11 and 3.02-3.05 observation reader (on the shared line reader): header
// parser and the epoch decoder that keeps the primary L1-band signal of every satellite.
#include "gnss/rinex/obs_reader.hpp"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <string_view>
#include <utility>

#include "../text/fields.hpp"
#include "../text/line_reader.hpp"

namespace urbantoll::gnss {
namespace {

using text::column;
using text::FieldStatus;
using text::is_blank;
using text::rest_of;
using text::trim;

/// Observation files: a last line without end-of-line means the file was cut (the last value may
/// be cut short and still parse); a trailing DOS end-of-file marker is tolerated; lines <= 64 KiB.
constexpr text::LineRules kObsLineRules{
    .reject_unterminated_last_line = true, .dos_eof_marker = true, .max_line_bytes = std::size_t{64} << 10};

/// Fortran F fields (no exponent) and I fields.
FieldStatus parse_fixed(std::string_view field, double& out) {
  return text::parse_real(field, out, text::Exponent::Forbidden);
}
FieldStatus parse_int(std::string_view field, int& out) { return text::parse_integer(field, out); }

// Systems are indexed like GnssSystem (G R E C J S), plus IRNSS ('I'): a valid RINEX 3 system
// that is validated but never output (GnssSystem has no IRNSS).
constexpr int kSlotCount = 7;
constexpr int kIrnssSlot = 6;
constexpr int kGlonassSlot = static_cast<int>(GnssSystem::Glonass);

int system_slot(char letter) {
  switch (letter) {
    case 'G':
      return 0;
    case 'R':
      return 1;
    case 'E':
      return 2;
    case 'C':
      return 3;
    case 'J':
      return 4;
    case 'S':
      return 5;
    case 'I':
      return 6;
    default:
      return -1;
  }
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_upper(char c) { return c >= 'A' && c <= 'Z'; }

char char_at(std::string_view line, std::size_t i) { return i < line.size() ? line[i] : ' '; }

/// A printable excerpt of a line for error messages.
std::string excerpt(std::string_view line) {
  std::string s(line.substr(0, std::min<std::size_t>(line.size(), 48)));
  for (char& c : s) {
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) > 0x7e) c = '?';
  }
  return "'" + s + (line.size() > 48 ? "...'" : "'");
}

bool valid_civil(const CivilTime& c) {
  static constexpr std::array<int, 12> kDays{31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (c.year < 1980 || c.year > 2099 || c.month < 1 || c.month > 12) return false;
  const bool leap = (c.year % 4 == 0 && c.year % 100 != 0) || c.year % 400 == 0;
  const int days = kDays[static_cast<std::size_t>(c.month - 1)] + (c.month == 2 && leap ? 1 : 0);
  return c.day >= 1 && c.day <= days && c.hour >= 0 && c.hour <= 23 && c.minute >= 0 && c.minute <= 59 &&
         c.second >= 0.0 && c.second < 61.0;
}

/// Header labels of RINEX 2.10/2.11 and 3.02-3.05; anything else in columns 61-80 is malformed
/// (typically a data line where a header record was expected).
bool known_label(std::string_view label, bool v2) {
  static constexpr std::array<std::string_view, 36> kCommon{"RINEX VERSION / TYPE",
                                                            "PGM / RUN BY / DATE",
                                                            "COMMENT",
                                                            "MARKER NAME",
                                                            "MARKER NUMBER",
                                                            "MARKER TYPE",
                                                            "OBSERVER / AGENCY",
                                                            "REC # / TYPE / VERS",
                                                            "ANT # / TYPE",
                                                            "APPROX POSITION XYZ",
                                                            "ANTENNA: DELTA H/E/N",
                                                            "ANTENNA: DELTA X/Y/Z",
                                                            "ANTENNA: PHASECENTER",
                                                            "ANTENNA: B.SIGHT XYZ",
                                                            "ANTENNA: ZERODIR AZI",
                                                            "ANTENNA: ZERODIR XYZ",
                                                            "CENTER OF MASS: XYZ",
                                                            "DOI",
                                                            "LICENSE OF USE",
                                                            "STATION INFORMATION",
                                                            "SYS / # / OBS TYPES",
                                                            "SIGNAL STRENGTH UNIT",
                                                            "INTERVAL",
                                                            "TIME OF FIRST OBS",
                                                            "TIME OF LAST OBS",
                                                            "RCV CLOCK OFFS APPL",
                                                            "SYS / DCBS APPLIED",
                                                            "SYS / PCVS APPLIED",
                                                            "SYS / SCALE FACTOR",
                                                            "SYS / PHASE SHIFT",
                                                            "GLONASS SLOT / FRQ #",
                                                            "GLONASS COD/PHS/BIS",
                                                            "LEAP SECONDS",
                                                            "# OF SATELLITES",
                                                            "PRN / # OF OBS",
                                                            "END OF HEADER"};
  if (v2 && (label == "# / TYPES OF OBSERV" || label == "WAVELENGTH FACT L1/2")) return true;
  return std::find(kCommon.begin(), kCommon.end(), label) != kCommon.end();
}

/// Indices (into a system's observation types) of the four observables of one signal.
struct Signal {
  int code = -1;
  int phase = -1;
  int doppler = -1;
  int snr = -1;
};

struct SystemTable {
  bool declared = false;
  std::vector<std::string> types;
  std::vector<Signal> candidates;  // primary signal, in priority order
};

struct SatRef {
  int slot = 0;
  int prn = 0;
};

struct PendingList {
  char system = 0;
  int expected = 0;  // > 0 while a multi-line record is in progress
  std::vector<std::string> codes;
};

}  // namespace

class RinexObsReader::Impl {
 public:
  Impl(const std::filesystem::path& file, RinexObsOptions options)
      : in_(file, kObsLineRules), options_(options) {
    read_header();
  }

  const RinexObsHeader& header() const { return header_; }
  long line_number() const { return in_.line_number(); }
  std::uint64_t bytes_read() const { return in_.consumed(); }
  std::uint64_t skipped_events() const { return skipped_; }

  bool next(ObsEpoch& out) {
    if (failed_) fail(in_.line_number(), "reader stopped by an earlier parse error");
    try {
      return v2_ ? next_v2(out) : next_v3(out);
    } catch (...) {
      failed_ = true;
      throw;
    }
  }

 private:
  [[noreturn]] void fail(long line, const std::string& what) const {
    throw ParseError(in_.name(), line, what);
  }
  [[noreturn]] void fail(const std::string& what) const { fail(in_.line_number(), what); }

  // ---------------------------------------------------------------------------------- header

  static std::string_view label_of(std::string_view line) {
    return line.size() <= 60 ? std::string_view{} : trim(line.substr(60));
  }

  void read_header() {
    std::string_view line;
    if (!in_.next(line)) fail(1, "empty file: no RINEX VERSION / TYPE record");
    if (label_of(line) != "RINEX VERSION / TYPE") fail("first record is not RINEX VERSION / TYPE");
    parse_version(line);
    for (;;) {
      if (!in_.next(line)) fail("unexpected end of file: missing END OF HEADER");
      const std::string_view label = label_of(line);
      if (label.empty()) fail("header record without a label (missing END OF HEADER?): " + excerpt(line));
      if (label == "END OF HEADER") break;
      if (!known_label(label, v2_)) fail("unknown header label '" + std::string(label) + "'");
      header_record(line, label, false);
    }
    finish_records();
    if (header_.obs_types.empty()) {
      fail(v2_ ? "header has no # / TYPES OF OBSERV record" : "header has no SYS / # / OBS TYPES record");
    }
    if (!time_system_given_) header_.time_system = default_time_system();
    build_tables();
  }

  void parse_version(std::string_view line) {
    double version = 0.0;
    if (parse_fixed(column(line, 0, 9), version) != FieldStatus::Ok) fail("bad RINEX version field");
    version_x100_ = static_cast<int>(std::lround(version * 100.0));
    static constexpr std::array<int, 6> kSupported{210, 211, 302, 303, 304, 305};
    if (std::find(kSupported.begin(), kSupported.end(), version_x100_) == kSupported.end() ||
        std::abs(version * 100.0 - version_x100_) > 1e-6) {
      fail("unsupported RINEX version " + std::string(trim(column(line, 0, 9))) +
           " (supported: 2.10, 2.11, 3.02-3.05)");
    }
    header_.version = version_x100_ / 100.0;
    v2_ = version_x100_ < 300;
    if (char_at(line, 20) != 'O') fail("not an observation file (file type must be 'O')");
    char sys = char_at(line, 40);
    if (v2_ && sys == ' ') sys = 'G';
    const std::string_view allowed = v2_ ? "GRESM" : "GRECJSIM";
    if (allowed.find(sys) == std::string_view::npos) {
      fail(std::string("unsupported satellite system '") + sys + "' in RINEX VERSION / TYPE");
    }
    header_.file_system = sys;
  }

  /// One header record (also the header records inside flag 3/4 event records: then only the
  /// observation types and GLONASS slots are applied, the rest is informational).
  void header_record(std::string_view line, std::string_view label, bool in_body) {
    if (types_.expected > 0 && label != (v2_ ? "# / TYPES OF OBSERV" : "SYS / # / OBS TYPES")) {
      fail("observation type record incomplete: continuation line expected");
    }
    if (glonass_remaining_ > 0 && label != "GLONASS SLOT / FRQ #") {
      fail("GLONASS SLOT / FRQ # record incomplete: continuation line expected");
    }
    if (label == "SYS / # / OBS TYPES") {
      if (v2_) fail("SYS / # / OBS TYPES record in a RINEX 2 file");
      parse_v3_types(line, in_body);
    } else if (label == "# / TYPES OF OBSERV") {
      if (!v2_) fail("# / TYPES OF OBSERV record in a RINEX 3 file");
      parse_v2_types(line, in_body);
    } else if (label == "GLONASS SLOT / FRQ #") {
      parse_glonass_slots(line);
    } else if (in_body) {
      return;
    } else if (label == "MARKER NAME") {
      header_.marker_name = std::string(trim(column(line, 0, 60)));
    } else if (label == "APPROX POSITION XYZ") {
      for (int i = 0; i < 3; ++i) {
        double v = 0.0;
        if (parse_fixed(column(line, static_cast<std::size_t>(14 * i), 14), v) == FieldStatus::Bad) {
          fail("bad number in APPROX POSITION XYZ");
        }
        header_.approx_position_m[i] = v;
      }
    } else if (label == "INTERVAL") {
      if (parse_fixed(column(line, 0, 10), header_.interval_s) == FieldStatus::Bad ||
          header_.interval_s < 0) {
        fail("bad INTERVAL");
      }
    } else if (label == "LEAP SECONDS") {
      int leap = 0;
      if (parse_int(column(line, 0, 6), leap) != FieldStatus::Ok || leap < 0 || leap > 100) {
        fail("bad LEAP SECONDS");
      }
      header_.leap_seconds = leap;
    } else if (label == "TIME OF FIRST OBS") {
      parse_first_obs(line);
    }
  }

  /// At END OF HEADER and after an event record: multi-line records must be complete.
  void finish_records() {
    if (types_.expected > 0) fail("observation type record incomplete: fewer types than declared");
    if (glonass_remaining_ > 0) fail("GLONASS SLOT / FRQ # record incomplete: fewer slots than declared");
  }

  static bool valid_v3_type(std::string_view code) {
    if (code.size() != 3 || std::string_view("CLDSIX").find(code[0]) == std::string_view::npos) return false;
    if (!is_digit(code[1])) return false;
    return is_upper(code[2]) || ((code[0] == 'I' || code[0] == 'X') && code[2] == ' ');
  }

  static bool valid_v2_type(std::string_view code) {
    return code.size() == 2 && std::string_view("CPLDS").find(code[0]) != std::string_view::npos &&
           code[1] >= '1' && code[1] <= '9';
  }

  // SYS / # / OBS TYPES: A1, 2X, I3, 13(1X, A3); continuation lines have columns 0-5 blank.
  void parse_v3_types(std::string_view line, bool in_body) {
    const char sys = line[0];
    if (sys != ' ') {
      if (types_.expected > 0) fail("SYS / # / OBS TYPES: continuation line expected");
      if (system_slot(sys) < 0) fail(std::string("unknown satellite system letter '") + sys + "'");
      int count = 0;
      if (!is_blank(column(line, 1, 2)) || parse_int(column(line, 3, 3), count) != FieldStatus::Ok ||
          count < 1) {
        fail("SYS / # / OBS TYPES: bad number of observation types");
      }
      if (!in_body && header_.obs_types.count(sys) != 0) {
        fail(std::string("SYS / # / OBS TYPES: system '") + sys + "' declared twice");
      }
      types_ = PendingList{sys, count, {}};
    } else {
      if (types_.expected == 0) fail("SYS / # / OBS TYPES: continuation line without a preceding record");
      if (!is_blank(column(line, 0, 6))) fail("SYS / # / OBS TYPES: bad continuation line");
    }
    const int on_line = std::min(13, types_.expected - static_cast<int>(types_.codes.size()));
    for (int i = 0; i < 13; ++i) {
      const auto col = static_cast<std::size_t>(6 + 4 * i);
      const std::string_view code = column(line, col + 1, 3);
      if (char_at(line, col) != ' ') fail("SYS / # / OBS TYPES: misaligned observation types");
      if (i < on_line) {
        if (!valid_v3_type(code))
          fail("SYS / # / OBS TYPES: bad observation type '" + std::string(code) + "'");
        if (std::find(types_.codes.begin(), types_.codes.end(), code) != types_.codes.end()) {
          fail("SYS / # / OBS TYPES: observation type " + std::string(code) + " listed twice");
        }
        types_.codes.emplace_back(code);
      } else if (!is_blank(code)) {
        fail("SYS / # / OBS TYPES: more observation types than declared");
      }
    }
    if (!is_blank(column(line, 58, 2))) fail("SYS / # / OBS TYPES: misaligned observation types");
    if (static_cast<int>(types_.codes.size()) == types_.expected) {
      header_.obs_types[types_.system] = std::move(types_.codes);
      types_ = PendingList{};
      tables_dirty_ = true;
    }
  }

  // # / TYPES OF OBSERV: I6, 9(4X, A2); continuation lines have the count blank.
  void parse_v2_types(std::string_view line, bool in_body) {
    if (!is_blank(column(line, 0, 6))) {
      if (types_.expected > 0) fail("# / TYPES OF OBSERV: continuation line expected");
      int count = 0;
      if (parse_int(column(line, 0, 6), count) != FieldStatus::Ok || count < 1) {
        fail("# / TYPES OF OBSERV: bad number of observation types");
      }
      if (!in_body && !header_.obs_types.empty()) fail("# / TYPES OF OBSERV declared twice");
      types_ = PendingList{' ', count, {}};
    } else if (types_.expected == 0) {
      fail("# / TYPES OF OBSERV: continuation line without a preceding record");
    }
    const int on_line = std::min(9, types_.expected - static_cast<int>(types_.codes.size()));
    for (int i = 0; i < 9; ++i) {
      const auto col = static_cast<std::size_t>(6 + 6 * i);
      const std::string_view code = column(line, col + 4, 2);
      if (!is_blank(column(line, col, 4))) fail("# / TYPES OF OBSERV: misaligned observation types");
      if (i < on_line) {
        if (!valid_v2_type(code))
          fail("# / TYPES OF OBSERV: bad observation type '" + std::string(code) + "'");
        if (std::find(types_.codes.begin(), types_.codes.end(), code) != types_.codes.end()) {
          fail("# / TYPES OF OBSERV: observation type " + std::string(code) + " listed twice");
        }
        types_.codes.emplace_back(code);
      } else if (!is_blank(code)) {
        fail("# / TYPES OF OBSERV: more observation types than declared");
      }
    }
    if (static_cast<int>(types_.codes.size()) == types_.expected) {
      const std::string_view letters =
          header_.file_system == 'M' ? "GRES" : std::string_view(&header_.file_system, 1);
      header_.obs_types.clear();
      for (const char c : letters) header_.obs_types[c] = types_.codes;
      types_ = PendingList{};
      tables_dirty_ = true;
    }
  }

  // GLONASS SLOT / FRQ #: I3, 1X, 8(A1, I2, 1X, I2, 1X); continuation lines have the count blank.
  void parse_glonass_slots(std::string_view line) {
    if (!is_blank(column(line, 0, 3))) {
      if (glonass_remaining_ > 0) fail("GLONASS SLOT / FRQ #: continuation line expected");
      if (parse_int(column(line, 0, 3), glonass_remaining_) != FieldStatus::Ok || glonass_remaining_ < 0 ||
          glonass_remaining_ > kMaxPrn) {
        glonass_remaining_ = 0;
        fail("GLONASS SLOT / FRQ #: bad number of satellites");
      }
    } else if (glonass_remaining_ == 0) {
      fail("GLONASS SLOT / FRQ #: continuation line without a preceding record");
    }
    const int on_line = std::min(8, glonass_remaining_);
    if (char_at(line, 3) != ' ') fail("GLONASS SLOT / FRQ #: misaligned entries");
    for (int i = 0; i < 8; ++i) {
      const std::string_view entry = column(line, static_cast<std::size_t>(4 + 7 * i), 7);
      if (i >= on_line) {
        if (!is_blank(entry)) fail("GLONASS SLOT / FRQ #: more entries than declared");
        continue;
      }
      int slot = 0;
      int k = 0;
      if (char_at(entry, 0) != 'R' || parse_int(column(entry, 1, 2), slot) != FieldStatus::Ok ||
          char_at(entry, 3) != ' ' || parse_int(column(entry, 4, 2), k) != FieldStatus::Ok ||
          char_at(entry, 6) != ' ' || slot < 1 || slot > kMaxPrn || k < -7 || k > 13) {
        fail("GLONASS SLOT / FRQ #: bad entry '" + std::string(entry) + "'");
      }
      header_.glonass_slot_frequency[slot] = k;
      glonass_channel_[static_cast<std::size_t>(slot)] = static_cast<std::int8_t>(k);
    }
    glonass_remaining_ -= on_line;
  }

  // TIME OF FIRST OBS: 5I6, F13.7, 5X, A3.
  void parse_first_obs(std::string_view line) {
    CivilTime c;
    int* const fields[5] = {&c.year, &c.month, &c.day, &c.hour, &c.minute};
    for (int i = 0; i < 5; ++i) {
      if (parse_int(column(line, static_cast<std::size_t>(6 * i), 6), *fields[i]) != FieldStatus::Ok) {
        fail("TIME OF FIRST OBS: bad date");
      }
    }
    if (parse_fixed(column(line, 30, 13), c.second) != FieldStatus::Ok || !valid_civil(c)) {
      fail("TIME OF FIRST OBS: bad date");
    }
    const std::string_view ts = trim(column(line, 48, 3));
    if (ts.empty()) {
      header_.time_system = default_time_system();
    } else if (ts == "GPS") {
      header_.time_system = 'G';
    } else if (ts == "GAL") {
      header_.time_system = 'E';
    } else if (ts == "QZS") {
      header_.time_system = 'J';
    } else if (ts == "BDT") {
      header_.time_system = 'C';
    } else if (ts == "GLO") {
      header_.time_system = 'R';
    } else {
      fail("unsupported time system '" + std::string(ts) + "' in TIME OF FIRST OBS");
    }
    time_system_given_ = true;
    header_.first_obs = to_gpst(c);
  }

  /// Time system when the header does not name one: the system's own for single-system files.
  char default_time_system() const {
    switch (header_.file_system) {
      case 'R':
      case 'E':
      case 'C':
      case 'J':
        return header_.file_system;
      default:
        return 'G';
    }
  }

  GpsTime to_gpst(const CivilTime& c) const {
    switch (header_.time_system) {
      case 'C':
        return GpsTime::from_civil(c) - kBdtMinusGpst_s;  // GPST = BDT + 14 s
      case 'R':
        return gps_from_glonass(c);
      default:
        return GpsTime::from_civil(c);  // GPST; GST and QZSST are steered to it
    }
  }

  static std::string obs_code(char type, std::string_view band) {
    std::string code(1, type);
    code.append(band);
    return code;
  }

  void build_tables() {
    std::size_t max_types = 0;
    for (auto& t : tables_) t = SystemTable{};
    for (const auto& [letter, types] : header_.obs_types) {
      SystemTable& t = tables_[static_cast<std::size_t>(system_slot(letter))];
      t.declared = true;
      t.types = types;
      max_types = std::max(max_types, types.size());
      const auto find = [&types](const std::string& code) {
        const auto it = std::find(types.begin(), types.end(), code);
        return it == types.end() ? -1 : static_cast<int>(it - types.begin());
      };
      for (const std::string_view signal : primary_signals(letter)) {
        // RINEX 2: whole codes "C1" / "P1" with carrier, Doppler and C/N0 from L1, D1, S1.
        // RINEX 3: band + attribute "1C" -> C1C, L1C, D1C, S1C.
        const std::string_view band = v2_ ? std::string_view("1") : signal;
        Signal s;
        s.code = v2_ ? find(std::string(signal)) : find(obs_code('C', band));
        if (s.code < 0) continue;
        s.phase = find(obs_code('L', band));
        s.doppler = find(obs_code('D', band));
        s.snr = find(obs_code('S', band));
        t.candidates.push_back(s);
      }
    }
    values_.assign(max_types, 0.0);
    lli_.assign(max_types, 0);
    tables_dirty_ = false;
  }

  /// Primary L1-band signal per system, in priority order (RINEX 2: whole codes; RINEX 3:
  /// band + attribute).
  std::vector<std::string_view> primary_signals(char letter) const {
    if (v2_) {
      if (letter == 'G' || letter == 'R') return {"C1", "P1"};
      return {"C1"};
    }
    switch (letter) {
      case 'G':
        return {"1C", "1W", "1P", "1X", "1S", "1L"};
      case 'R':
        return {"1C", "1P"};
      case 'E':
        return {"1C", "1X", "1B"};
      case 'J':
        return {"1C", "1X", "1S", "1L"};
      case 'S':
        return {"1C"};
      case 'C':
        // B1I is band 2 from RINEX 3.03 on; 3.02 labels it band 1 (3.04+ band 1 is B1C: not used).
        if (version_x100_ < 303) return {"2I", "1I", "2X", "1X"};
        return {"2I", "2X"};
      default:
        return {};
    }
  }

  // ---------------------------------------------------------------------------------- epochs

  /// Next line where an epoch record is due; blank lines are accepted only at the end of the file.
  bool next_epoch_line(std::string_view& line) {
    if (!in_.next(line)) return false;
    if (!is_blank(line)) return true;
    const long blank_line = in_.line_number();
    while (in_.next(line)) {
      if (!is_blank(line)) fail(blank_line, "blank line where an epoch record was expected");
    }
    return false;
  }

  int epoch_flag(std::string_view line, std::size_t blank_col) const {
    const char f = char_at(line, blank_col + 2);
    if (!is_blank(column(line, blank_col, 2)) || !(f == ' ' || (f >= '0' && f <= '6'))) {
      fail("bad epoch flag field in epoch record " + excerpt(line));
    }
    return f == ' ' ? 0 : f - '0';
  }

  int epoch_count(std::string_view field, std::string_view line) const {
    int n = 0;
    if (parse_int(field, n) == FieldStatus::Bad || n < 0)
      fail("bad number of satellites in epoch record " + excerpt(line));
    return n;
  }

  /// Epoch time from integer fields at the given (first, width) spans and the seconds field.
  GpsTime epoch_time(std::string_view line, const std::array<std::pair<std::size_t, std::size_t>, 5>& spans,
                     std::size_t sec_col, bool two_digit_year) const {
    CivilTime c;
    int* const fields[5] = {&c.year, &c.month, &c.day, &c.hour, &c.minute};
    bool ok = true;
    for (std::size_t i = 0; i < 5; ++i) {
      ok = ok && parse_int(column(line, spans[i].first, spans[i].second), *fields[i]) == FieldStatus::Ok;
    }
    ok = ok && parse_fixed(column(line, sec_col, 11), c.second) == FieldStatus::Ok;
    if (ok && two_digit_year) {
      ok = c.year >= 0 && c.year <= 99;
      c.year += c.year < 80 ? 2000 : 1900;
    }
    if (!ok || !valid_civil(c)) fail("bad epoch date/time in epoch record " + excerpt(line));
    return to_gpst(c);
  }

  GpsTime epoch_time_v3(std::string_view line) const {
    static constexpr std::array<std::size_t, 5> kSeparators{1, 6, 9, 12, 15};
    for (const std::size_t col : kSeparators) {
      if (char_at(line, col) != ' ') fail("bad epoch date/time in epoch record " + excerpt(line));
    }
    return epoch_time(line, {{{2, 4}, {7, 2}, {10, 2}, {13, 2}, {16, 2}}}, 18, false);
  }

  GpsTime epoch_time_v2(std::string_view line) const {
    return epoch_time(line, {{{0, 3}, {3, 3}, {6, 3}, {9, 3}, {12, 3}}}, 15, true);
  }

  /// Event records (flags 2-5): `count` header records follow. Observation types and GLONASS slots
  /// redefined there are applied; everything else is informational.
  void skip_special_records(int count, long epoch_line) {
    std::string_view line;
    for (int k = 0; k < count; ++k) {
      if (!in_.next(line)) {
        fail("unexpected end of file: event record at line " + std::to_string(epoch_line) + " announces " +
             std::to_string(count) + " special records, found " + std::to_string(k));
      }
      if (!v2_ && !line.empty() && line[0] == '>') {
        fail("special record count mismatch: event record at line " + std::to_string(epoch_line) +
             " announces " + std::to_string(count) + ", found " + std::to_string(k));
      }
      const std::string_view label = label_of(line);
      if (label.empty() || !known_label(label, v2_)) {
        fail("special record of an event is not a header record: " + excerpt(line));
      }
      header_record(line, label, true);
    }
    finish_records();
    if (tables_dirty_) build_tables();
    ++skipped_;
  }

  void begin_epoch(ObsEpoch& out, const GpsTime& t, int flag) {
    out.time = t;
    out.stamp_s = t.tow_s();
    out.gps_time_valid = true;
    out.flag = flag;
    out.sats.clear();
    seen_.reset();
  }

  SatRef parse_sat(char letter, std::string_view prn_field) {
    if (v2_ && letter == ' ') letter = 'G';
    const int slot = system_slot(letter);
    if (slot < 0) fail(std::string("unknown satellite system letter '") + letter + "'");
    if (!tables_[static_cast<std::size_t>(slot)].declared) {
      fail(std::string("satellite system '") + letter + "' has no observation types in the header");
    }
    int prn = 0;
    if (parse_int(prn_field, prn) != FieldStatus::Ok || prn < 1 || prn > kMaxPrn) {
      fail(std::string("bad satellite number '") + letter + std::string(prn_field) + "'");
    }
    const auto bit = static_cast<std::size_t>(slot * kMaxPrn + prn - 1);
    if (seen_.test(bit))
      fail(std::string("satellite ") + letter + std::string(prn_field) + " listed twice in epoch");
    seen_.set(bit);
    return SatRef{slot, prn};
  }

  /// Observation fields (F14.3, LLI I1, SSI I1) [first, first + count) of a system, starting at
  /// column `col` of the line; blank fields read as 0.
  void parse_fields(std::string_view line, std::size_t col, int first, int count, const SystemTable& t) {
    for (int i = 0; i < count; ++i, col += 16) {
      const auto idx = static_cast<std::size_t>(first + i);
      if (parse_fixed(column(line, col, 14), values_[idx]) == FieldStatus::Bad) {
        fail("bad number " + excerpt(column(line, col, 14)) + " in observation " + t.types[idx] +
             " (columns " + std::to_string(col + 1) + "-" + std::to_string(col + 14) + ")");
      }
      const char lli = char_at(line, col + 14);
      const char ssi = char_at(line, col + 15);
      if (!(lli == ' ' || (lli >= '0' && lli <= '7')) || !(ssi == ' ' || is_digit(ssi))) {
        fail("bad LLI/SSI flags in observation " + t.types[idx] + " (columns " + std::to_string(col + 15) +
             "-" + std::to_string(col + 16) + ")");
      }
      lli_[idx] = static_cast<std::uint8_t>(lli == ' ' ? 0 : lli - '0');
    }
  }

  void emit(ObsEpoch& out, SatRef s, const SystemTable& t) const {
    if (s.slot == kIrnssSlot || ((options_.system_mask >> s.slot) & 1U) == 0) return;
    for (const Signal& sig : t.candidates) {
      const double range_m = values_[static_cast<std::size_t>(sig.code)];
      if (range_m == 0.0) continue;
      SatObservation o;
      o.sat = SatId{static_cast<GnssSystem>(s.slot), static_cast<std::uint8_t>(s.prn)};
      o.pseudorange_m = range_m;
      if (sig.phase >= 0) {
        o.carrier_cycles = values_[static_cast<std::size_t>(sig.phase)];
        o.lli = lli_[static_cast<std::size_t>(sig.phase)];
      }
      if (sig.doppler >= 0) o.doppler_hz = values_[static_cast<std::size_t>(sig.doppler)];
      if (sig.snr >= 0) o.cn0_dbhz = values_[static_cast<std::size_t>(sig.snr)];
      if (s.slot == kGlonassSlot) o.glonass_channel = glonass_channel_[static_cast<std::size_t>(s.prn)];
      out.sats.push_back(o);
      return;
    }
  }

  [[noreturn]] void too_many_sats(int count) const {
    fail("epoch declares " + std::to_string(count) + " satellites, more than the capacity of " +
         std::to_string(kMaxSatsPerEpoch));
  }

  // RINEX 3: "> yyyy mm dd hh mm ss.sssssss  f nnn      clock-offset", then one line per satellite.
  bool next_v3(ObsEpoch& out) {
    std::string_view line;
    for (;;) {
      if (!next_epoch_line(line)) return false;
      const long epoch_line = in_.line_number();
      if (line[0] != '>') fail("expected an epoch record starting with '>', got " + excerpt(line));
      const int flag = epoch_flag(line, 29);
      const int count = epoch_count(column(line, 32, 3), line);
      if (flag >= 2 && flag <= 5) {
        if (!is_blank(column(line, 1, 28))) (void)epoch_time_v3(line);
        skip_special_records(count, epoch_line);
        continue;
      }
      const GpsTime t = epoch_time_v3(line);
      double clock_s = 0.0;
      if (!is_blank(column(line, 35, 6)) || parse_fixed(column(line, 41, 15), clock_s) == FieldStatus::Bad ||
          !is_blank(rest_of(line, 56))) {
        fail("bad receiver clock offset field in epoch record " + excerpt(line));
      }
      if (count > static_cast<int>(kMaxSatsPerEpoch)) too_many_sats(count);
      begin_epoch(out, t, flag);
      for (int k = 0; k < count; ++k) {
        if (!in_.next(line)) {
          fail("unexpected end of file: epoch at line " + std::to_string(epoch_line) + " declares " +
               std::to_string(count) + " satellites, found " + std::to_string(k));
        }
        if (line.size() < 3 || line[0] == '>') {
          fail("satellite count mismatch: epoch at line " + std::to_string(epoch_line) + " declares " +
               std::to_string(count) + " satellites, found " + std::to_string(k));
        }
        const SatRef s = parse_sat(line[0], line.substr(1, 2));
        const SystemTable& t_sys = tables_[static_cast<std::size_t>(s.slot)];
        const int n = static_cast<int>(t_sys.types.size());
        parse_fields(line, 3, 0, n, t_sys);
        if (!is_blank(rest_of(line, static_cast<std::size_t>(3 + 16 * n)))) {
          fail("data beyond the " + std::to_string(n) + " observation types declared for system " +
               std::string(1, line[0]));
        }
        if (flag != 6) emit(out, s, t_sys);
      }
      if (flag == 6) {
        ++skipped_;
        continue;
      }
      return true;
    }
  }

  // RINEX 2: " yy mm dd hh mm ss.sssssss  f nnn" + 12 satellites per line (continued from column 32),
  // receiver clock offset in columns 68-79; then ceil(types / 5) lines of 5 fields per satellite.
  bool next_v2(ObsEpoch& out) {
    std::string_view line;
    for (;;) {
      if (!next_epoch_line(line)) return false;
      const long epoch_line = in_.line_number();
      if (line.size() > 80) fail("epoch record longer than 80 columns");
      const int flag = epoch_flag(line, 26);
      const int count = epoch_count(column(line, 29, 3), line);
      if (flag >= 2 && flag <= 5) {
        if (!is_blank(column(line, 0, 26))) (void)epoch_time_v2(line);
        skip_special_records(count, epoch_line);
        continue;
      }
      const GpsTime t = epoch_time_v2(line);
      double clock_s = 0.0;
      if (parse_fixed(column(line, 68, 12), clock_s) == FieldStatus::Bad) {
        fail("bad receiver clock offset field in epoch record " + excerpt(line));
      }
      if (count > static_cast<int>(kMaxSatsPerEpoch)) too_many_sats(count);
      begin_epoch(out, t, flag);
      std::array<SatRef, kMaxSatsPerEpoch> sats{};
      for (int k = 0; k < count; ++k) {
        if (k > 0 && k % 12 == 0) {
          if (!in_.next(line)) {
            fail("unexpected end of file in the satellite list of the epoch at line " +
                 std::to_string(epoch_line));
          }
          if (line.size() > 80 || !is_blank(column(line, 0, 32))) {
            fail("expected a continuation of the satellite list of the epoch at line " +
                 std::to_string(epoch_line));
          }
        }
        const auto col = static_cast<std::size_t>(32 + 3 * (k % 12));
        const std::string_view id = column(line, col, 3);
        if (is_blank(id)) {
          fail("satellite count mismatch: epoch declares " + std::to_string(count) + " satellites, lists " +
               std::to_string(k));
        }
        sats[static_cast<std::size_t>(k)] = parse_sat(id[0], column(id, 1, 2));
      }
      const int listed_on_last = count == 0 ? 0 : (count - 1) % 12 + 1;
      if (!is_blank(column(line, static_cast<std::size_t>(32 + 3 * listed_on_last),
                           static_cast<std::size_t>(36 - 3 * listed_on_last)))) {
        fail("satellite count mismatch: epoch declares " + std::to_string(count) + " satellites, lists more");
      }
      const int n = static_cast<int>(v2_types_count());
      for (int k = 0; k < count; ++k) {
        const SatRef s = sats[static_cast<std::size_t>(k)];
        const SystemTable& t_sys = tables_[static_cast<std::size_t>(s.slot)];
        for (int first = 0; first < n; first += 5) {
          if (!in_.next(line)) {
            fail("unexpected end of file: epoch at line " + std::to_string(epoch_line) + " declares " +
                 std::to_string(count) + " satellites, found " + std::to_string(k));
          }
          const int on_line = std::min(5, n - first);
          if (line.size() > 80) fail("observation record longer than 80 columns");
          parse_fields(line, 0, first, on_line, t_sys);
          if (!is_blank(rest_of(line, static_cast<std::size_t>(16 * on_line)))) {
            fail("data beyond the declared observation types");
          }
        }
        if (flag != 6) emit(out, s, t_sys);
      }
      if (flag == 6) {
        ++skipped_;
        continue;
      }
      return true;
    }
  }

  std::size_t v2_types_count() const { return header_.obs_types.begin()->second.size(); }

  text::LineReader in_;
  RinexObsOptions options_;
  RinexObsHeader header_;
  int version_x100_ = 0;
  bool v2_ = false;
  bool failed_ = false;
  bool time_system_given_ = false;
  bool tables_dirty_ = false;
  std::uint64_t skipped_ = 0;
  PendingList types_;
  int glonass_remaining_ = 0;
  std::array<SystemTable, kSlotCount> tables_;
  std::array<std::int8_t, kMaxPrn + 1> glonass_channel_{};
  std::vector<double> values_;
  std::vector<std::uint8_t> lli_;
  std::bitset<static_cast<std::size_t>(kSlotCount* kMaxPrn)> seen_;
};

RinexObsReader::RinexObsReader(const std::filesystem::path& file, RinexObsOptions options)
    : impl_(std::make_unique<Impl>(file, options)) {}
RinexObsReader::~RinexObsReader() = default;
RinexObsReader::RinexObsReader(RinexObsReader&&) noexcept = default;
RinexObsReader& RinexObsReader::operator=(RinexObsReader&&) noexcept = default;

const RinexObsHeader& RinexObsReader::header() const { return impl_->header(); }
bool RinexObsReader::next(ObsEpoch& out) { return impl_->next(out); }
long RinexObsReader::line_number() const { return impl_->line_number(); }
std::uint64_t RinexObsReader::bytes_read() const { return impl_->bytes_read(); }
std::uint64_t RinexObsReader::skipped_events() const { return impl_->skipped_events(); }

}  // namespace urbantoll::gnss
