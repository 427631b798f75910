// One vehicle's charging: its fixes in time order become trips (closed after a silence), each trip
// a path clipped to the zones and priced; duplicates and out-of-order fixes are counted rejections.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tolling/charging/charge_fix.hpp"
#include "tolling/charging/charge_record.hpp"
#include "tolling/charging/charging_context.hpp"
#include "tolling/charging/daily_ledger.hpp"
#include "tolling/charging/decoded_path.hpp"
#include "tolling/charging/path_builder.hpp"
#include "tolling/charging/trip_pricer.hpp"
#include "tolling/charging/trip_summary.hpp"
#include "tolling/charging/zone_tracker.hpp"

namespace urbantoll::charging {

/// What the charging produced: records as they complete, summaries of the trips that closed.
/// One piece of a vehicle's charged path (ChargeOutput::route).
struct RouteRow {
  std::string vehicle, trip;
  TimedPiece piece;
};

struct ChargeOutput {
  std::vector<ChargeRecord> records;
  std::vector<TripSummary> trips;
  /// With keep_route, every piece of the charged path in driving order (solve --route).
  bool keep_route = false;
  std::vector<RouteRow> route;
};

/// What became of one fix.
enum class FixOutcome { Used, Unmatched, Duplicate, OutOfOrder };
const char* to_string(FixOutcome o);

class VehicleCharger {
 public:
  /// Throws std::invalid_argument for a null context or an empty vehicle id. An empty class is
  /// the tariff's default class.
  VehicleCharger(std::shared_ptr<const ChargingContext> context, std::string vehicle,
                 std::string vehicle_class = {});
  ~VehicleCharger();
  VehicleCharger(const VehicleCharger&) = delete;
  VehicleCharger& operator=(const VehicleCharger&) = delete;

  /// The next fix. A fix at the same time as the last accepted one is a Duplicate, an earlier one
  /// OutOfOrder: both ignored. A fix more than trip_silence_s after the last closes the trip first.
  FixOutcome add(const ChargeFix& fix, ChargeOutput& out);
  /// Closes the open trip if its last fix is more than trip_silence_s before now_ns (GPS ns, the
  /// clock of the fixes); true when it closed one.
  bool tick(std::int64_t now_ns, ChargeOutput& out);
  /// Closes the open trip (end of data).
  void close(ChargeOutput& out);

  bool in_trip() const { return trip_ != nullptr; }
  const std::string& vehicle() const { return vehicle_; }
  const std::string& vehicle_class() const { return vehicle_class_; }
  /// Applies from the next trip on.
  void set_vehicle_class(std::string vehicle_class);
  /// GPS ns of the last accepted fix (nullopt before the first).
  std::optional<std::int64_t> last_time_ns() const { return last_ns_; }
  /// The route decoder's counts over all trips (decoded path): its most held epochs is the bill's
  /// latency in epochs.
  const matching::RouteDecoderSummary& route_summary() const { return decoded_.summary(); }

 private:
  struct Trip;
  void open_trip(const ChargeFix& first);
  /// One step of the path into the trip: its gap, its pieces clipped to the zones and priced.
  void apply(const PathStep& step, ChargeOutput& out);

  std::shared_ptr<const ChargingContext> ctx_;
  std::string vehicle_, vehicle_class_;
  PathBuilder path_;
  DecodedPath decoded_;
  std::vector<PathStep> steps_;  // scratch
  ZoneTracker zones_;
  DailyLedger ledger_;
  std::unique_ptr<Trip> trip_;
  std::optional<std::int64_t> last_ns_;
  std::vector<ZoneEvent> events_;  // scratch
};

}  // namespace urbantoll::charging
