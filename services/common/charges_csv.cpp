#include "common/charges_csv.hpp"

#include <charconv>
#include <cstdio>

#include "tolling/charging/charging_time.hpp"

namespace urbantoll::service {
const char* charges_csv_header() {
  return "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence";
}

std::string iso_utc_ms(std::int64_t gps_time_ns) { return charging::iso_utc(gps_time_ns, true); }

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
