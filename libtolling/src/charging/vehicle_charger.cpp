// A vehicle's trips: fix -> path step -> zone events -> priced records; the trip closes after the
// silence or at the end of data and leaves its summary.
#include "tolling/charging/vehicle_charger.hpp"

#include <stdexcept>

#include "tolling/charging/charging_time.hpp"

namespace urbantoll::charging {

const char* to_string(FixOutcome o) {
  switch (o) {
    case FixOutcome::Used:
      return "used";
    case FixOutcome::Unmatched:
      return "unmatched";
    case FixOutcome::Duplicate:
      return "duplicate";
    case FixOutcome::OutOfOrder:
      return "out_of_order";
  }
  return "used";
}

struct VehicleCharger::Trip {
  TripPricer pricer;
  TripSummary summary;
};

namespace {

const ChargingContext& checked(const std::shared_ptr<const ChargingContext>& ctx) {
  if (!ctx) throw std::invalid_argument("charging: no context");
  return *ctx;
}

}  // namespace

VehicleCharger::VehicleCharger(std::shared_ptr<const ChargingContext> context, std::string vehicle,
                               std::string vehicle_class)
    : ctx_(std::move(context)),
      vehicle_(std::move(vehicle)),
      vehicle_class_(std::move(vehicle_class)),
      path_(*checked(ctx_).network, ctx_->options),
      decoded_(*ctx_->network, ctx_->frame, ctx_->options),
      zones_(*ctx_->network, *ctx_->zones) {
  if (vehicle_.empty()) throw std::invalid_argument("charging: empty vehicle id");
  if (vehicle_class_.empty()) vehicle_class_ = ctx_->tariff->default_vehicle_class();
}

VehicleCharger::~VehicleCharger() = default;

void VehicleCharger::set_vehicle_class(std::string vehicle_class) {
  vehicle_class_ = vehicle_class.empty() ? ctx_->tariff->default_vehicle_class() : std::move(vehicle_class);
}

void VehicleCharger::open_trip(const ChargeFix& first) {
  const std::string id = trip_id_from_gps_ns(first.time_ns);
  trip_ = std::make_unique<Trip>(Trip{TripPricer(*ctx_, vehicle_, vehicle_class_, id), TripSummary{}});
  trip_->summary.vehicle = vehicle_;
  trip_->summary.trip = id;
  trip_->summary.start_ns = first.time_ns;
  path_.reset();
  decoded_.reset();
  zones_.break_path();
  ledger_.forget_before(ctx_->tariff->local_day(utc_ns_from_gps_ns(first.time_ns)));
}

FixOutcome VehicleCharger::add(const ChargeFix& fix, ChargeOutput& out) {
  if (last_ns_ && fix.time_ns == *last_ns_) return FixOutcome::Duplicate;
  if (last_ns_ && fix.time_ns < *last_ns_) return FixOutcome::OutOfOrder;
  if (trip_ && static_cast<double>(fix.time_ns - *last_ns_) * 1e-9 > ctx_->options.trip_silence_s) close(out);
  last_ns_ = fix.time_ns;
  if (!trip_) open_trip(fix);
  TripSummary& s = trip_->summary;
  ++s.fixes;
  s.end_ns = fix.time_ns;
  bool used = false;
  if (ctx_->options.path_method == PathMethod::Decoded) {
    steps_.clear();
    used = decoded_.add(fix, steps_);
    for (const PathStep& step : steps_) apply(step, out);
  } else {
    const PathStep step = path_.add(fix);
    used = step.used;
    apply(step, out);
  }
  if (!fix.valid)
    ++s.invalid;
  else if (!used)
    ++s.unmatched;
  else
    ++s.matched;
  return used ? FixOutcome::Used : FixOutcome::Unmatched;
}

void VehicleCharger::apply(const PathStep& step, ChargeOutput& out) {
  TripSummary& s = trip_->summary;
  if (step.gap) {
    s.gaps.push_back(*step.gap);
    trip_->pricer.on_gap(*step.gap, ledger_, s, out.records);
    zones_.break_path();
  }
  for (const TimedPiece& p : step.pieces) {
    s.driven_m[evidence_index(p.evidence)] += p.piece.length_m();
    if (out.keep_route) out.route.push_back({vehicle_, s.trip, p});
    events_.clear();
    zones_.clip(p, events_);
    for (const ZoneEvent& e : events_) trip_->pricer.on_event(e, ledger_, s, out.records);
  }
}

bool VehicleCharger::tick(std::int64_t now_ns, ChargeOutput& out) {
  if (!trip_ || static_cast<double>(now_ns - *last_ns_) * 1e-9 <= ctx_->options.trip_silence_s) return false;
  close(out);
  return true;
}

void VehicleCharger::close(ChargeOutput& out) {
  if (!trip_) return;
  if (ctx_->options.path_method == PathMethod::Decoded) {
    steps_.clear();
    decoded_.finish(steps_);
    for (const PathStep& step : steps_) apply(step, out);
  }
  trip_->pricer.finish(ledger_, trip_->summary, out.records);
  out.trips.push_back(std::move(trip_->summary));
  trip_.reset();
}

}  // namespace urbantoll::charging
