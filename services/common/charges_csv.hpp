// charges.csv: one line per charge record (vehicle, zone, trip, UTC start/end, metres, amount,
// evidence), written by `audit charges --format csv` and by `solve --charges`; columns in docs/audit.md.
#pragma once

#include <cstdint>
#include <ostream>
#include <span>
#include <string>

#include "tolling/charging/charge_record.hpp"

namespace urbantoll::service {

/// The header line, without its newline.
const char* charges_csv_header();

/// GPS time in ns (FixRecord::time_ns's scale) as ISO 8601 UTC with milliseconds, truncated
/// towards the past: "2026-03-02T08:15:00.250Z" (GPS - UTC leap seconds from libgnss's table).
std::string iso_utc_ms(std::int64_t gps_time_ns);

/// The UTC day "YYYY-MM-DD" of a GPS time in ns (the day ChargeQuery::day filters on).
std::string utc_day(std::int64_t gps_time_ns);

/// A CSV field as RFC 4180 wants it: quoted (inner quotes doubled) when it holds a comma, a quote
/// or a line break, else as it is.
std::string csv_field(const std::string& text);

/// Writes the header and one line per record, in the given order.
void write_charges_csv(std::ostream& out, std::span<const charging::ChargeRecord> records);

}  // namespace urbantoll::service
