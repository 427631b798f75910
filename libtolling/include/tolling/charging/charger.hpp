// The charging of many vehicles: a VehicleCharger per vehicle id, created on its first fix, with
// its vehicle class, and counters of fixes used and rejected, gaps and trips.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "tolling/charging/vehicle_charger.hpp"

namespace urbantoll::charging {

struct ChargerCounters {
  std::uint64_t fixes_used = 0;       // matched fixes that extended a path
  std::uint64_t fixes_unmatched = 0;  // accepted without a matched position
  std::uint64_t rejected_duplicate = 0;
  std::uint64_t rejected_out_of_order = 0;
  std::uint64_t gaps = 0;   // in closed trips
  std::uint64_t trips = 0;  // closed
  std::uint64_t records = 0;
};

/// Thread-compatible, not thread-safe: one Charger per thread of use (the server: one per shard,
/// a vehicle's fixes always reaching the same shard); the context is shared read-only.
class Charger {
 public:
  /// Throws std::invalid_argument for a null context.
  explicit Charger(std::shared_ptr<const ChargingContext> context);

  /// The class of a vehicle (applies from its next trip); unknown vehicles get the tariff's default.
  void set_vehicle_class(const std::string& vehicle, const std::string& vehicle_class);
  /// A fix of `vehicle`, in time order per vehicle; counted (see VehicleCharger::add).
  FixOutcome add(const std::string& vehicle, const ChargeFix& fix, ChargeOutput& out);
  /// Closes the trips silent for longer than trip_silence_s at now_ns (GPS ns); returns how many.
  int tick(std::int64_t now_ns, ChargeOutput& out);
  /// Closes every open trip (end of data).
  void close_all(ChargeOutput& out);
  /// Closes the vehicle's open trip, if any (the server's own silence clock: replayed data's fix
  /// times are no clock); true when one closed.
  bool close(const std::string& vehicle, ChargeOutput& out);
  /// Closes its trip and drops the vehicle's state, daily totals included (an evicted vehicle).
  void forget(const std::string& vehicle, ChargeOutput& out);

  const ChargerCounters& counters() const { return counters_; }
  const ChargingContext& context() const { return *ctx_; }
  /// The route decoders' counts summed over the vehicles (max_held: the largest).
  matching::RouteDecoderSummary route_summary() const;
  std::size_t vehicles() const { return vehicles_.size(); }

 private:
  VehicleCharger& vehicle(const std::string& id);
  void count(const ChargeOutput& out, std::size_t records_before, std::size_t trips_before);

  std::shared_ptr<const ChargingContext> ctx_;
  std::map<std::string, std::unique_ptr<VehicleCharger>> vehicles_;
  std::map<std::string, std::string> classes_;
  ChargerCounters counters_;
};

}  // namespace urbantoll::charging
