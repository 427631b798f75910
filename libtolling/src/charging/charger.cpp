// Many vehicles' charging: dispatch by vehicle id, counters from what each call produced.
#include "tolling/charging/charger.hpp"

#include <algorithm>
#include <stdexcept>

namespace urbantoll::charging {

Charger::Charger(std::shared_ptr<const ChargingContext> context) : ctx_(std::move(context)) {
  if (!ctx_) throw std::invalid_argument("charging: no context");
}

void Charger::set_vehicle_class(const std::string& vehicle, const std::string& vehicle_class) {
  classes_[vehicle] = vehicle_class;
  const auto it = vehicles_.find(vehicle);
  if (it != vehicles_.end()) it->second->set_vehicle_class(vehicle_class);
}

VehicleCharger& Charger::vehicle(const std::string& id) {
  auto it = vehicles_.find(id);
  if (it == vehicles_.end()) {
    const auto c = classes_.find(id);
    auto v = std::make_unique<VehicleCharger>(ctx_, id, c == classes_.end() ? std::string() : c->second);
    it = vehicles_.emplace(id, std::move(v)).first;
  }
  return *it->second;
}

void Charger::count(const ChargeOutput& out, std::size_t records_before, std::size_t trips_before) {
  counters_.records += out.records.size() - records_before;
  for (std::size_t i = trips_before; i < out.trips.size(); ++i) {
    ++counters_.trips;
    counters_.gaps += out.trips[i].gaps.size();
  }
}

FixOutcome Charger::add(const std::string& vehicle_id, const ChargeFix& fix, ChargeOutput& out) {
  const std::size_t r = out.records.size(), t = out.trips.size();
  const FixOutcome o = vehicle(vehicle_id).add(fix, out);
  switch (o) {
    case FixOutcome::Used:
      ++counters_.fixes_used;
      break;
    case FixOutcome::Unmatched:
      ++counters_.fixes_unmatched;
      break;
    case FixOutcome::Duplicate:
      ++counters_.rejected_duplicate;
      break;
    case FixOutcome::OutOfOrder:
      ++counters_.rejected_out_of_order;
      break;
  }
  count(out, r, t);
  return o;
}

int Charger::tick(std::int64_t now_ns, ChargeOutput& out) {
  const std::size_t r = out.records.size(), t = out.trips.size();
  int closed = 0;
  for (auto& [id, v] : vehicles_) closed += v->tick(now_ns, out);
  count(out, r, t);
  return closed;
}

bool Charger::close(const std::string& vehicle_id, ChargeOutput& out) {
  const auto it = vehicles_.find(vehicle_id);
  if (it == vehicles_.end() || !it->second->in_trip()) return false;
  const std::size_t r = out.records.size(), t = out.trips.size();
  it->second->close(out);
  count(out, r, t);
  return true;
}

void Charger::forget(const std::string& vehicle_id, ChargeOutput& out) {
  close(vehicle_id, out);
  vehicles_.erase(vehicle_id);
}

void Charger::close_all(ChargeOutput& out) {
  const std::size_t r = out.records.size(), t = out.trips.size();
  for (auto& [id, v] : vehicles_) v->close(out);
  count(out, r, t);
}

matching::RouteDecoderSummary Charger::route_summary() const {
  matching::RouteDecoderSummary sum;
  for (const auto& [id, v] : vehicles_) {
    const matching::RouteDecoderSummary& r = v->route_summary();
    sum.fixes += r.fixes;
    sum.no_candidate += r.no_candidate;
    sum.settled += r.settled;
    sum.chains += r.chains;
    sum.forced += r.forced;
    sum.max_held = std::max(sum.max_held, r.max_held);
  }
  return sum;
}

}  // namespace urbantoll::charging
