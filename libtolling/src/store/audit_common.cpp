// UTC day ranges in GPS time and the verdict over records read from either engine.
#include "audit_common.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "gnss/time/gnss_time.hpp"
#include "tolling/store/hash_chain.hpp"

namespace urbantoll::store {
void utc_day_range_ns(const std::string& day, std::int64_t& start_ns, std::int64_t& end_ns) {
  gnss::CivilTime c;
  char tail = 0;
  const bool parsed =
      day.size() == 10 && std::sscanf(day.c_str(), "%4d-%2d-%2d%c", &c.year, &c.month, &c.day, &tail) == 3;
  // A real date reads back unchanged through the calendar (rejects 2026-02-30, month 13).
  const gnss::CivilTime back = parsed ? gnss::GpsTime::from_civil(c).to_civil() : gnss::CivilTime{};
  if (!parsed || back.year != c.year || back.month != c.month || back.day != c.day)
    throw std::invalid_argument("day \"" + day + "\": expected a UTC date YYYY-MM-DD");
  const gnss::CivilTime next = (gnss::GpsTime::from_civil(c) + 86400.0).to_civil();
  start_ns = gnss::gps_from_utc(c).to_ns();
  end_ns = gnss::gps_from_utc(gnss::CivilTime{next.year, next.month, next.day, 0, 0, 0.0}).to_ns();
}

ChainVerdict verify_read_chain(const std::string& vehicle, const std::vector<charging::ChargeRecord>& records,
                               const std::vector<bool>& bad_names) {
  ChainVerdict v = verify_chain_records(vehicle, records);
  for (std::size_t i = 0; i < records.size() && i < bad_names.size(); ++i) {
    if (!bad_names[i]) continue;
    if (v.intact || records[i].chain_index < v.first_bad_index) {
      v.intact = false;
      v.first_bad_index = records[i].chain_index;
      v.reason = "hash mismatch";
    }
    break;
  }
  return v;
}

}  // namespace urbantoll::store
