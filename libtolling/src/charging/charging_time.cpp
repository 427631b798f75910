// GPS ns -> UTC ns and ISO 8601 through gnss::GpsTime and its leap-second table.
#include "tolling/charging/charging_time.hpp"

#include <cstdio>

#include "gnss/time/gnss_time.hpp"

namespace urbantoll::charging {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr std::int64_t kGpsEpochUnix_s = 315'964'800;  // 1980-01-06T00:00:00Z in Unix seconds

/// Floor division (times before the GPS epoch round towards the past as well).
std::int64_t floor_div(std::int64_t a, std::int64_t b) {
  const std::int64_t q = a / b;
  return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

}  // namespace

std::int64_t utc_ns_from_gps_ns(std::int64_t gps_ns) {
  const int leap_s = gnss::leap_seconds_at_gps(gnss::GpsTime::from_ns(gps_ns));
  return gps_ns + (kGpsEpochUnix_s - leap_s) * kNsPerS;
}

std::string iso_utc(std::int64_t gps_ns, bool milliseconds) {
  const std::int64_t ms = floor_div(gps_ns, kNsPerMs);
  const std::int64_t whole_s = floor_div(ms, 1000);
  const gnss::CivilTime c = gnss::utc_from_gps(gnss::GpsTime::from_seconds(whole_s, 0.0));
  char buf[40];
  if (milliseconds)
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", c.year, c.month, c.day, c.hour,
                  c.minute, static_cast<int>(c.second), static_cast<int>(ms - whole_s * 1000));
  else
    std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02dZ", c.year, c.month, c.day, c.hour, c.minute,
                  static_cast<int>(c.second));
  return buf;
}

std::string trip_id_from_gps_ns(std::int64_t gps_ns) { return iso_utc(gps_ns, false); }

}  // namespace urbantoll::charging
