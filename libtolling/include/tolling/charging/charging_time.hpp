// The charging's clocks: fixes carry GPS time (ns since 1980-01-06), tariffs and trip ids use UTC
// (ns since 1970-01-01, ISO 8601); the leap seconds between them from libgnss's table.
#pragma once

#include <cstdint>
#include <string>

namespace urbantoll::charging {

/// UTC ns since 1970-01-01 of a GPS instant (ns since 1980-01-06 GPST).
std::int64_t utc_ns_from_gps_ns(std::int64_t gps_ns);
/// ISO 8601 UTC of a GPS instant, truncated towards the past to the whole second
/// ("2026-03-02T08:15:00Z") or to the millisecond ("2026-03-02T08:15:00.250Z").
std::string iso_utc(std::int64_t gps_ns, bool milliseconds);
/// A trip's id: ISO 8601 UTC of its first fix to the whole second, "2026-03-02T08:15:00Z".
std::string trip_id_from_gps_ns(std::int64_t gps_ns);

}  // namespace urbantoll::charging
