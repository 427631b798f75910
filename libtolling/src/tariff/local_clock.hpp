// A tariff's local time without global time-zone state: a fixed UTC offset plus a DST rule
// ("eu": +1 h from the last Sunday of March 01:00 UTC to the last Sunday of October 01:00 UTC).
#pragma once

#include <cstdint>
#include <string>

namespace urbantoll::tariff::detail {

constexpr std::int64_t kNsPerMin = 60'000'000'000LL;
constexpr std::int64_t kNsPerDay = 1440 * kNsPerMin;

enum class DstRule { None, Eu };

struct LocalClock {
  int utc_offset_min = 0;
  DstRule dst = DstRule::None;

  /// Local minus UTC at `utc_ns` [ns].
  std::int64_t offset_ns(std::int64_t utc_ns) const;
  /// The first DST switch strictly after `utc_ns` (INT64_MAX without DST).
  std::int64_t next_switch_utc_ns(std::int64_t utc_ns) const;
};

/// Days since 1970-01-01 of a local instant (floor), and back.
std::int64_t day_index(std::int64_t local_ns);
/// "YYYY-MM-DD" of a day index; parse_date returns false on a malformed or impossible date.
std::string date_text(std::int64_t day);
bool parse_date(const std::string& text, std::int64_t* day);
/// 0 = Monday ... 6 = Sunday.
int weekday(std::int64_t day);

}  // namespace urbantoll::tariff::detail
