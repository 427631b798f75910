// Local civil time for tariffs: offsets and DST switches computed with the C++20 calendar types
// (std::chrono::year_month_weekday_last), no time-zone database and no process-wide TZ.
#include "local_clock.hpp"

#include <chrono>
#include <cstdio>
#include <limits>

namespace urbantoll::tariff::detail {

namespace {

using namespace std::chrono;

constexpr std::int64_t kNsPerHour = 60 * kNsPerMin;

/// 01:00 UTC of the last Sunday of `month` in `year` [ns since the epoch].
std::int64_t last_sunday_0100_utc(int year, unsigned month) {
  const sys_days d{
      year_month_weekday_last{std::chrono::year{year}, std::chrono::month{month}, weekday_last{Sunday}}};
  return static_cast<std::int64_t>(d.time_since_epoch().count()) * kNsPerDay + kNsPerHour;
}

int utc_year(std::int64_t utc_ns) {
  const year_month_day ymd{sys_days{days{day_index(utc_ns)}}};
  return static_cast<int>(ymd.year());
}

}  // namespace

std::int64_t LocalClock::offset_ns(std::int64_t utc_ns) const {
  std::int64_t offset = utc_offset_min * kNsPerMin;
  if (dst == DstRule::Eu) {
    const int y = utc_year(utc_ns);
    if (utc_ns >= last_sunday_0100_utc(y, 3) && utc_ns < last_sunday_0100_utc(y, 10)) offset += kNsPerHour;
  }
  return offset;
}

std::int64_t LocalClock::next_switch_utc_ns(std::int64_t utc_ns) const {
  if (dst == DstRule::None) return std::numeric_limits<std::int64_t>::max();
  const int y = utc_year(utc_ns);
  for (const std::int64_t t :
       {last_sunday_0100_utc(y, 3), last_sunday_0100_utc(y, 10), last_sunday_0100_utc(y + 1, 3)}) {
    if (t > utc_ns) return t;
  }
  return std::numeric_limits<std::int64_t>::max();
}

std::int64_t day_index(std::int64_t local_ns) {
  return local_ns >= 0 ? local_ns / kNsPerDay : -((-local_ns + kNsPerDay - 1) / kNsPerDay);
}

std::string date_text(std::int64_t day) {
  const year_month_day ymd{sys_days{days{day}}};
  char buf[16];
  std::snprintf(buf, sizeof buf, "%04d-%02u-%02u", static_cast<int>(ymd.year()),
                static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()));
  return buf;
}

bool parse_date(const std::string& text, std::int64_t* day) {
  int y = 0;
  unsigned m = 0, d = 0;
  char tail = 0;
  if (text.size() != 10 || text[4] != '-' || text[7] != '-' ||
      std::sscanf(text.c_str(), "%4d-%2u-%2u%c", &y, &m, &d, &tail) != 3) {
    return false;
  }
  const year_month_day ymd{std::chrono::year{y}, std::chrono::month{m}, std::chrono::day{d}};
  if (!ymd.ok()) return false;
  *day = sys_days{ymd}.time_since_epoch().count();
  return true;
}

int weekday(std::int64_t day) {
  return static_cast<int>(std::chrono::weekday{sys_days{days{day}}}.iso_encoding()) - 1;
}

}  // namespace urbantoll::tariff::detail
