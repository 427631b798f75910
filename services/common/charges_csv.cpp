#include "common/charges_csv.hpp"

#include <charconv>
#include <cstdio>

#include "gnss/time/gnss_time.hpp"

namespace urbantoll::service {
namespace {

constexpr std::int64_t kNsPerMs = 1000000;
constexpr std::int64_t kMsPerS = 1000;

/// Floor division (times before the GPS epoch round towards the past as well).
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

gnss::CivilTime utc_of_whole_second(std::int64_t gps_s) {
  return gnss::utc_from_gps(gnss::GpsTime::from_seconds(gps_s, 0.0));
}

}  // namespace

const char* charges_csv_header() {
  return "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence";
}

std::string iso_utc_ms(std::int64_t gps_time_ns) {
  const std::int64_t ms = floor_div(gps_time_ns, kNsPerMs);
  const std::int64_t whole_s = floor_div(ms, kMsPerS);
  const gnss::CivilTime c = utc_of_whole_second(whole_s);
  char buf[40];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", c.year, c.month, c.day, c.hour,
                c.minute, static_cast<int>(c.second), static_cast<int>(ms - whole_s * kMsPerS));
  return buf;
}

std::string utc_day(std::int64_t gps_time_ns) { return iso_utc_ms(gps_time_ns).substr(0, 10); }

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (const char ch : text) {
    if (ch == '"') quoted += '"';
    quoted += ch;
  }
  return quoted + '"';
}

void write_charges_csv(std::ostream& out, std::span<const charging::ChargeRecord> records) {
  out << charges_csv_header() << '\n';
  char metres[64];
  for (const auto& r : records) {
    const auto done =
        std::to_chars(metres, metres + sizeof metres, r.distance_m, std::chars_format::fixed, 3);
    out << csv_field(r.vehicle) << ',' << csv_field(r.zone) << ',' << csv_field(r.trip) << ','
        << iso_utc_ms(r.start_ns) << ',' << iso_utc_ms(r.end_ns) << ',' << std::string_view(metres, done.ptr)
        << ',' << r.amount_minor << ',' << csv_field(r.currency) << ',' << charging::to_string(r.evidence)
        << '\n';
  }
}

}  // namespace urbantoll::service
