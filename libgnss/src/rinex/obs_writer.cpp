#include "gnss/rinex/obs_writer.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gnss/core/sat_id.hpp"

namespace urbantoll::gnss {
namespace {

/// value padded / cut to exactly width characters (left-aligned).
std::string field(const std::string& value, std::size_t width) {
  std::string s = value.substr(0, width);
  s.resize(width, ' ');
  return s;
}

/// RINEX epoch times carry 7 decimals: round once, so that seconds never print as 60.0000000.
CivilTime civil_rounded(const GpsTime& t) {
  const double frac = std::round(t.fraction_s() * 1e7) / 1e7;
  return GpsTime::from_seconds(t.whole_seconds(), frac).to_civil();
}

bool fits_f14_3(double v) { return std::isfinite(v) && v > -999999999.9995 && v < 9999999999.9995; }

void append_f14_3(std::string& out, double v, SatId sat, const char* what) {
  if (!fits_f14_3(v)) {
    throw std::invalid_argument("RINEX writer: " + std::string(what) + " of " + sat.to_string() +
                                " does not fit F14.3: " + std::to_string(v));
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "%14.3f", v);
  out += buf;
}

}  // namespace

std::vector<std::string> rinex3_primary_codes(char system_letter) {
  if (system_letter == 'C') return {"C2I", "L2I", "D2I", "S2I"};
  return {"C1C", "L1C", "D1C", "S1C"};
}

RinexObsWriter::RinexObsWriter(RinexObsWriterHeader header) : header_(std::move(header)) {
  if (header_.systems.empty()) throw std::invalid_argument("RINEX writer: no satellite system declared");
  for (const char c : header_.systems) {
    if (std::string_view("GRECJS").find(c) == std::string_view::npos)
      throw std::invalid_argument(std::string("RINEX writer: unsupported system letter '") + c + "'");
  }
}

void RinexObsWriter::header_line(const std::string& content, const char* label) {
  out_ += field(content, 60);
  out_ += field(label, 20);
  // Trailing blanks of the label column are kept: the record is 80 columns.
  out_ += '\n';
}

void RinexObsWriter::write_header(const GpsTime& first) {
  char buf[128];
  const char file_system = header_.systems.size() == 1 ? header_.systems[0] : 'M';
  std::snprintf(buf, sizeof buf, "%9.2f%11s%-20s%c%19s", 3.03, "", "OBSERVATION DATA", file_system, "");
  header_line(buf, "RINEX VERSION / TYPE");
  header_line(field(header_.program, 20) + field(header_.run_by, 20) + field(header_.date, 20),
              "PGM / RUN BY / DATE");
  for (const std::string& c : header_.comments) header_line(c, "COMMENT");
  header_line(header_.marker_name, "MARKER NAME");
  header_line(field(header_.marker_type, 20), "MARKER TYPE");
  header_line(field(header_.observer, 20) + field(header_.agency, 40), "OBSERVER / AGENCY");
  header_line(field(header_.receiver_number, 20) + field(header_.receiver_type, 20) +
                  field(header_.receiver_version, 20),
              "REC # / TYPE / VERS");
  header_line(field(header_.antenna_number, 20) + field(header_.antenna_type, 20), "ANT # / TYPE");
  std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", header_.approx_position_m.x(),
                header_.approx_position_m.y(), header_.approx_position_m.z());
  header_line(buf, "APPROX POSITION XYZ");
  std::snprintf(buf, sizeof buf, "%14.4f%14.4f%14.4f", 0.0, 0.0, 0.0);
  header_line(buf, "ANTENNA: DELTA H/E/N");
  for (const char c : header_.systems) {
    const auto codes = rinex3_primary_codes(c);
    std::string s(1, c);
    std::snprintf(buf, sizeof buf, "  %3zu", codes.size());
    s += buf;
    for (const auto& code : codes) s += " " + code;
    header_line(s, "SYS / # / OBS TYPES");
  }
  header_line("DBHZ", "SIGNAL STRENGTH UNIT");
  if (header_.interval_s > 0) {
    std::snprintf(buf, sizeof buf, "%10.3f", header_.interval_s);
    header_line(buf, "INTERVAL");
  }
  const CivilTime c = civil_rounded(header_.first_obs.value_or(first));
  std::snprintf(buf, sizeof buf, "%6d%6d%6d%6d%6d%13.7f%5s%3s", c.year, c.month, c.day, c.hour, c.minute,
                c.second, "", "GPS");
  header_line(buf, "TIME OF FIRST OBS");
  for (const char sys : header_.systems) header_line(std::string(1, sys), "SYS / PHASE SHIFT");
  // GLONASS SLOT / FRQ #: I3, 1X, 8(A1, I2.2, 1X, I2, 1X), continuation lines with the count blank.
  {
    const auto& slots = header_.glonass_slot_frequency;
    std::snprintf(buf, sizeof buf, "%3zu ", slots.size());
    std::string s = buf;
    int on_line = 0;
    for (const auto& [slot, k] : slots) {
      if (slot < 1 || slot > kMaxPrn || k < -7 || k > 13)
        throw std::invalid_argument("RINEX writer: bad GLONASS slot/frequency " + std::to_string(slot) + "/" +
                                    std::to_string(k));
      if (on_line == 8) {
        header_line(s, "GLONASS SLOT / FRQ #");
        s = "    ";
        on_line = 0;
      }
      std::snprintf(buf, sizeof buf, "R%02d %2d ", slot, k);
      s += buf;
      ++on_line;
    }
    header_line(s, "GLONASS SLOT / FRQ #");
  }
  header_line(" C1C    0.000 C1P    0.000 C2C    0.000 C2P    0.000", "GLONASS COD/PHS/BIS");
  if (header_.leap_seconds >= 0) {
    std::snprintf(buf, sizeof buf, "%6d", header_.leap_seconds);
    header_line(buf, "LEAP SECONDS");
  }
  header_line("", "END OF HEADER");
  header_written_ = true;
}

void RinexObsWriter::write(const ObsEpoch& epoch) {
  if (last_ && epoch.time < *last_)
    throw std::invalid_argument("RINEX writer: epoch " + epoch.time.to_iso() + " precedes the previous one");
  if (epoch.flag < 0 || epoch.flag > 1) throw std::invalid_argument("RINEX writer: only epoch flags 0 and 1");
  for (const SatObservation& o : epoch.sats) {
    if (!o.sat.valid() || header_.systems.find(system_letter(o.sat.system)) == std::string::npos)
      throw std::invalid_argument("RINEX writer: satellite " + o.sat.to_string() +
                                  " of an undeclared system");
  }
  if (!header_written_) write_header(epoch.time);
  last_ = epoch.time;
  char buf[96];
  const CivilTime c = civil_rounded(epoch.time);
  std::snprintf(buf, sizeof buf, "> %4d %02d %02d %02d %02d%11.7f  %d%3zu\n", c.year, c.month, c.day, c.hour,
                c.minute, c.second, epoch.flag, epoch.sats.size());
  out_ += buf;
  for (const SatObservation& o : epoch.sats) {
    const std::size_t start = out_.size();
    std::snprintf(buf, sizeof buf, "%c%02d", system_letter(o.sat.system), static_cast<int>(o.sat.prn));
    out_ += buf;
    const double values[4] = {o.pseudorange_m, o.carrier_cycles, o.doppler_hz, o.cn0_dbhz};
    static constexpr const char* kWhat[4] = {"pseudorange", "carrier phase", "Doppler", "C/N0"};
    for (int i = 0; i < 4; ++i) {
      if (values[i] == 0.0) {
        out_.append(14, ' ');
      } else {
        append_f14_3(out_, values[i], o.sat, kWhat[i]);
      }
      const bool lli = i == 1 && o.lli != 0 && values[1] != 0.0;
      out_ += lli ? static_cast<char>('0' + (o.lli & 7)) : ' ';
      out_ += ' ';
    }
    while (out_.size() > start && out_.back() == ' ') out_.pop_back();
    out_ += '\n';
  }
  ++epochs_;
}

void RinexObsWriter::finish() {
  if (!header_written_) write_header(header_.first_obs.value_or(GpsTime{}));
}

std::string RinexObsWriter::take() {
  std::string s;
  s.swap(out_);
  return s;
}

}  // namespace urbantoll::gnss
