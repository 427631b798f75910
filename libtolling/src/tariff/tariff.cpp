// Tariff queries: the band in force for a zone and vehicle class at a UTC instant and until when,
// entry fees, daily caps, exempt roads and local days, on rules read by tariff_file.cpp.
#include "tolling/tariff/tariff.hpp"

#include <fstream>
#include <limits>
#include <sstream>

#include "tariff_rules.hpp"

namespace urbantoll::tariff {

struct Tariff::Impl {
  detail::TariffRules rules;

  /// The rules for this zone and class, or nullptr (unknown zone, exempt class, class not priced).
  const detail::ClassRules* rules_for(std::string_view zone_id, std::string_view vehicle_class) const {
    const auto zone = rules.zones.find(zone_id);
    if (zone == rules.zones.end()) return nullptr;
    auto cls = rules.vehicle_exempt.find(vehicle_class);
    if (cls == rules.vehicle_exempt.end()) cls = rules.vehicle_exempt.find(rules.default_vehicle_class);
    if (cls == rules.vehicle_exempt.end() || cls->second) return nullptr;
    auto it = zone->second.classes.find(cls->first);
    if (it == zone->second.classes.end()) it = zone->second.classes.find("*");
    return it == zone->second.classes.end() ? nullptr : &it->second;
  }

  detail::DayType day_type(std::int64_t day) const {
    if (rules.holidays.contains(day)) return detail::kHoliday;
    const int wd = detail::weekday(day);
    return wd == 5 ? detail::kSaturday : wd == 6 ? detail::kSunday : detail::kWeekday;
  }
};

Tariff::Tariff() : impl_(std::make_unique<Impl>()) {}
Tariff::~Tariff() = default;
Tariff::Tariff(Tariff&&) noexcept = default;
Tariff& Tariff::operator=(Tariff&&) noexcept = default;
Tariff::Tariff(const Tariff& other) : impl_(std::make_unique<Impl>(*other.impl_)) {}
Tariff& Tariff::operator=(const Tariff& other) {
  if (this != &other) impl_ = std::make_unique<Impl>(*other.impl_);
  return *this;
}

Tariff Tariff::parse(const std::string& json_text, const std::string& source_name) {
  Tariff t;
  t.impl_->rules = detail::read_tariff(json_text, source_name);
  return t;
}

Tariff Tariff::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw TariffError(path + ": cannot open");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return parse(buffer.str(), path);
}

const std::string& Tariff::currency() const { return impl_->rules.currency; }
int Tariff::minor_unit_exponent() const { return impl_->rules.minor_unit_exponent; }
const std::string& Tariff::default_vehicle_class() const { return impl_->rules.default_vehicle_class; }

std::vector<std::string> Tariff::zone_ids() const {
  std::vector<std::string> ids;
  for (const auto& [id, z] : impl_->rules.zones) ids.push_back(id);
  return ids;  // std::map: sorted
}

BandAt Tariff::band_at(std::string_view zone_id, std::string_view vehicle_class, std::int64_t utc_ns) const {
  BandAt out;
  out.until_utc_ns = std::numeric_limits<std::int64_t>::max();
  const detail::ClassRules* rules = impl_->rules_for(zone_id, vehicle_class);
  if (rules == nullptr) return out;  // never charged: the answer does not change
  const detail::LocalClock& clock = impl_->rules.clock;
  const std::int64_t local_ns = utc_ns + clock.offset_ns(utc_ns);
  const std::int64_t day = detail::day_index(local_ns);
  const std::int64_t now = local_ns - day * detail::kNsPerDay;  // since local midnight
  const detail::DayType type = impl_->day_type(day);
  std::int64_t next = detail::kNsPerDay;  // local midnight at the latest
  for (const detail::Band& b : rules->bands) {
    if (!b.days[type]) continue;
    if (b.from_ns <= now && now < b.to_ns) {
      out.charged = true;
      out.band = b.id;
      out.minor_per_km = b.minor_per_km;
    }
    if (b.from_ns > now) next = std::min(next, b.from_ns);
    if (b.to_ns > now) next = std::min(next, b.to_ns);
  }
  // A local boundary maps to UTC at today's offset; a DST switch before it comes first anyway.
  out.until_utc_ns = std::min(utc_ns + (next - now), clock.next_switch_utc_ns(utc_ns));
  return out;
}

std::int64_t Tariff::entry_fee_minor(std::string_view zone_id, std::string_view vehicle_class,
                                     std::int64_t utc_ns) const {
  const detail::ClassRules* rules = impl_->rules_for(zone_id, vehicle_class);
  if (rules == nullptr || !band_at(zone_id, vehicle_class, utc_ns).charged) return 0;
  return rules->entry_fee_minor;
}

std::optional<std::int64_t> Tariff::daily_cap_minor(std::string_view zone_id,
                                                    std::string_view vehicle_class) const {
  const detail::ClassRules* rules = impl_->rules_for(zone_id, vehicle_class);
  return rules == nullptr ? std::nullopt : rules->daily_cap_minor;
}

bool Tariff::exempt(const map::RoadSegment& segment) const {
  const auto& r = impl_->rules;
  return r.exempt_segment_ids.contains(segment.id) || r.exempt_highways.contains(segment.highway) ||
         (!segment.name.empty() && r.exempt_names.contains(segment.name));
}

std::string Tariff::local_day(std::int64_t utc_ns) const {
  return detail::date_text(detail::day_index(utc_ns + impl_->rules.clock.offset_ns(utc_ns)));
}

}  // namespace urbantoll::tariff
