// Tariffs: per-km rates by time band, day type and vehicle class, flat entry fees, daily caps,
// exempt roads; money in integer minor units with a currency. JSON, schema in docs/tolling.md.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::tariff {

/// A malformed tariff file: what and where (file, JSON pointer).
class TariffError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The rate in force at one instant for one zone and vehicle class.
struct BandAt {
  bool charged = false;           // false: no rate applies (outside every band, or class exempt)
  std::string band;               // the band's id
  std::int64_t minor_per_km = 0;  // minor units per km
  /// UTC ns at which this answer may change next (a band boundary, midnight, a DST change): the
  /// charging splits a stretch there.
  std::int64_t until_utc_ns = 0;
};

class Tariff {
 public:
  static Tariff load(const std::string& path);  // TariffError with the location
  static Tariff parse(const std::string& json_text, const std::string& source_name);

  const std::string& currency() const;
  /// ISO 4217 minor unit exponent of the currency (2 for GBP: 1 pound = 100 pence).
  int minor_unit_exponent() const;
  /// The zone ids the tariff prices, sorted (to check them against a ZoneSet).
  std::vector<std::string> zone_ids() const;
  /// Rate for zone `zone_id` and `vehicle_class` at `utc_ns` (ns since 1970-01-01 UTC).
  BandAt band_at(std::string_view zone_id, std::string_view vehicle_class, std::int64_t utc_ns) const;
  /// Flat fee on entering the zone at `utc_ns` (0 when none), charged once per local day.
  std::int64_t entry_fee_minor(std::string_view zone_id, std::string_view vehicle_class,
                               std::int64_t utc_ns) const;
  /// Most one vehicle pays in one zone in one local day, if capped.
  std::optional<std::int64_t> daily_cap_minor(std::string_view zone_id, std::string_view vehicle_class) const;
  /// Whether driving this segment is free (listed by segment id, or by tag: highway class, name).
  bool exempt(const map::RoadSegment& segment) const;
  /// The tariff's local calendar day of `utc_ns`, "YYYY-MM-DD" (caps and entry fees are per day).
  std::string local_day(std::int64_t utc_ns) const;
  /// The vehicle class used when a vehicle has none (or one the tariff does not list).
  const std::string& default_vehicle_class() const;

  Tariff();
  ~Tariff();
  Tariff(Tariff&&) noexcept;
  Tariff& operator=(Tariff&&) noexcept;
  Tariff(const Tariff&);
  Tariff& operator=(const Tariff&);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::tariff
