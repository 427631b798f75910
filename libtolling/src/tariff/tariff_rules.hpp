// A tariff's rules once read and checked: bands per day type, fees and caps per zone and vehicle
// class, vehicle classes with exemptions, holidays, exempt roads, the local clock.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "local_clock.hpp"

namespace urbantoll::tariff::detail {

enum DayType { kWeekday = 0, kSaturday = 1, kSunday = 2, kHoliday = 3, kDayTypes = 4 };

struct Band {
  std::string id;
  std::array<bool, kDayTypes> days{};
  std::int64_t from_ns = 0, to_ns = 0;  // since local midnight, from < to <= 24 h
  std::int64_t minor_per_km = 0;
};

struct ClassRules {
  std::vector<Band> bands;
  std::int64_t entry_fee_minor = 0;
  std::optional<std::int64_t> daily_cap_minor;
};

struct ZoneRules {
  std::map<std::string, ClassRules, std::less<>> classes;  // "*": every class not listed
};

struct TariffRules {
  std::string currency;
  int minor_unit_exponent = 2;
  LocalClock clock;
  std::set<std::int64_t> holidays;  // local day indices
  std::string default_vehicle_class;
  std::map<std::string, bool, std::less<>> vehicle_exempt;  // class -> exempt
  std::map<std::string, ZoneRules, std::less<>> zones;
  std::set<std::string, std::less<>> exempt_segment_ids, exempt_highways, exempt_names;
};

/// Reads and checks a tariff document; TariffError "<source>: <JSON pointer>: <what>".
TariffRules read_tariff(const std::string& json_text, const std::string& source_name);

}  // namespace urbantoll::tariff::detail
