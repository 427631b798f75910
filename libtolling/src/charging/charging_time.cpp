// GPS ns -> UTC ns and ISO 8601 through gnss::GpsTime and its leap-second table.
#include "tolling/charging/charging_time.hpp"

#include <cstdio>

#include "gnss/time/gnss_time.hpp"

namespace urbantoll::charging {

namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kGpsEpochUnix_s = 315'964'800;  // 1980-01-06T00:00:00Z in Unix seconds

gnss::GpsTime gps_time(std::int64_t gps_ns) {
  std::int64_t whole = gps_ns / kNsPerS, rest = gps_ns % kNsPerS;
  if (rest < 0) {
    rest += kNsPerS;
    --whole;
  }
  return gnss::GpsTime::from_seconds(whole, static_cast<double>(rest) * 1e-9);
}

}  // namespace

std::int64_t utc_ns_from_gps_ns(std::int64_t gps_ns) {
  const int leap_s = gnss::leap_seconds_at_gps(gps_time(gps_ns));
  return gps_ns + (kGpsEpochUnix_s - leap_s) * kNsPerS;
}

std::string trip_id_from_gps_ns(std::int64_t gps_ns) {
  const gnss::CivilTime c = gnss::utc_from_gps(gps_time(gps_ns));
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02dZ", c.year, c.month, c.day, c.hour, c.minute,
                static_cast<int>(c.second));
  return buf;
}

}  // namespace urbantoll::charging
