// Trip pricing. Band splits: a part [t0, t1] (GPS) maps to UTC [u0, u1]; when the band answered at
// u0 ends at until < u1, the part is cut at the fraction (until - u0) / (u1 - u0) of its length, the
// time there being exactly t0 + (until - u0), and the rest priced again from there.
#include "tolling/charging/trip_pricer.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "tolling/charging/charging_time.hpp"
#include "tolling/charging/fix_evidence.hpp"

namespace urbantoll::charging {

namespace {

// Consecutive path pieces whose ends meet closer than this [m] are one entry of detail's path.
constexpr double kJoin_m = 1e-6;

nlohmann::json gap_json(const PathGap& g) {
  return {{"reason", g.reason},
          {"start_ns", g.start_ns},
          {"end_ns", g.end_ns},
          {"skipped_fixes", g.skipped_fixes},
          {"from_segment", g.from_segment},
          {"to_segment", g.to_segment},
          {"network_m", g.network_m}};
}

}  // namespace

std::int64_t amount_minor(double distance_m, std::int64_t minor_per_km) {
  const double x = distance_m * static_cast<double>(minor_per_km) / 1000.0;
  return static_cast<std::int64_t>(std::floor(x + 0.5));
}

TripPricer::TripPricer(const ChargingContext& context, std::string vehicle, std::string vehicle_class,
                       std::string trip)
    : ctx_(context),
      vehicle_(std::move(vehicle)),
      vehicle_class_(std::move(vehicle_class)),
      trip_(std::move(trip)),
      zones_(context.zone_ids.size()) {}

ChargeStatus TripPricer::status_for(Evidence e) const {
  EvidencePolicy p = EvidencePolicy::Charge;
  if (e == Evidence::Degraded) p = ctx_.options.degraded_policy;
  if (e == Evidence::Bridged) p = ctx_.options.bridged_policy;
  switch (p) {
    case EvidencePolicy::Charge:
      return ChargeStatus::Charged;
    case EvidencePolicy::LowerBound:
      return ChargeStatus::LowerBound;
    case EvidencePolicy::Hold:
      return ChargeStatus::Held;
  }
  return ChargeStatus::Charged;
}

void TripPricer::on_event(const ZoneEvent& event, DailyLedger& ledger, TripSummary& summary,
                          std::vector<ChargeRecord>& out) {
  if (event.zone >= zones_.size()) return;
  ZoneState& z = zones_[event.zone];
  if (event.kind == ZoneEvent::Kind::Part) return on_part(event, ledger, summary, out);
  ++summary.crossings;
  (z.open.active ? z.open.crossings : z.pending_crossings).push_back(event);
  if (event.kind == ZoneEvent::Kind::Exit) {
    close(event.zone, ledger, summary, out);
    z.pending_crossings.clear();
    z.pending_exempt_m = 0.0;
  }
}

void TripPricer::on_gap(const PathGap& gap, DailyLedger& ledger, TripSummary& summary,
                        std::vector<ChargeRecord>& out) {
  for (std::uint32_t z = 0; z < zones_.size(); ++z) {
    if (zones_[z].open.active) zones_[z].open.gaps.push_back(gap);
    close(z, ledger, summary, out);
    zones_[z].pending_crossings.clear();
    zones_[z].pending_exempt_m = 0.0;
  }
}

void TripPricer::finish(DailyLedger& ledger, TripSummary& summary, std::vector<ChargeRecord>& out) {
  for (std::uint32_t z = 0; z < zones_.size(); ++z) close(z, ledger, summary, out);
}

void TripPricer::on_part(const ZoneEvent& part, DailyLedger& ledger, TripSummary& summary,
                         std::vector<ChargeRecord>& out) {
  const std::uint32_t zone = part.zone;
  ZoneState& z = zones_[zone];
  if (part.starts_visit) {
    close(zone, ledger, summary, out);
    ++z.visit;
  }
  const double len = part.piece.piece.length_m();
  if (ctx_.exempt_segment.at(part.piece.piece.key)) {
    summary.exempt_m += len;
    (z.open.active ? z.open.exempt_m : z.pending_exempt_m) += len;
    return;
  }
  TimedPiece rest = part.piece;
  for (;;) {
    check_entry(zone, rest, ledger, summary, out);
    const std::int64_t u0 = utc_ns_from_gps_ns(rest.start_ns), u1 = utc_ns_from_gps_ns(rest.end_ns);
    const tariff::BandAt band = ctx_.tariff->band_at(ctx_.zone_ids[zone], vehicle_class_, u0);
    const double rest_m = rest.piece.length_m();
    if (!(band.until_utc_ns > u0 && band.until_utc_ns < u1) || !(rest_m > 0.0)) {
      charge(zone, rest, band, ledger, summary, out);
      return;
    }
    const double cut_m = rest_m * static_cast<double>(band.until_utc_ns - u0) / static_cast<double>(u1 - u0);
    const std::int64_t cut_ns = rest.start_ns + (band.until_utc_ns - u0);
    TimedPiece head = sub_piece(rest, 0.0, cut_m);
    head.end_ns = cut_ns;
    charge(zone, head, band, ledger, summary, out);
    rest = sub_piece(rest, cut_m, rest_m);
    rest.start_ns = cut_ns;
  }
}

void TripPricer::check_entry(std::uint32_t zone, const TimedPiece& piece, DailyLedger& ledger,
                             TripSummary& summary, std::vector<ChargeRecord>& out) {
  const std::int64_t utc = utc_ns_from_gps_ns(piece.start_ns);
  const DailyLedger::Key key{zone, ctx_.tariff->local_day(utc)};
  if (ledger.entry_paid(key)) return;
  const std::int64_t fee = ctx_.tariff->entry_fee_minor(ctx_.zone_ids[zone], vehicle_class_, utc);
  if (fee <= 0) return;
  ledger.pay_entry(key);
  Open o;
  o.record.evidence = Evidence::Entry;
  o.record.band = "entry";
  o.record.start_ns = o.record.end_ns = piece.start_ns;
  o.record.amount_minor = fee;
  o.record.status =
      status_for(piece.evidence) == ChargeStatus::Held ? ChargeStatus::Held : ChargeStatus::Charged;
  o.visit = zones_[zone].visit;
  o.crossings = zones_[zone].open.active ? std::vector<ZoneEvent>{} : zones_[zone].pending_crossings;
  std::int64_t capped_from = -1;
  o.record.zone = ctx_.zone_ids[zone];
  emit(zone, o.record, ledger, summary, out, &capped_from);
  out.back().detail_json = detail(o, capped_from);
}

void TripPricer::charge(std::uint32_t zone, const TimedPiece& piece, const tariff::BandAt& band,
                        DailyLedger& ledger, TripSummary& summary, std::vector<ChargeRecord>& out) {
  ZoneState& z = zones_[zone];
  if (!band.charged) {  // no rate: the stretch before ends here
    close(zone, ledger, summary, out);
    return;
  }
  Open& o = z.open;
  if (o.active && (o.record.band != band.band || o.record.evidence != piece.evidence ||
                   o.minor_per_km != band.minor_per_km || o.visit != z.visit))
    close(zone, ledger, summary, out);
  if (!o.active) start(zone, piece, band);
  const double len = piece.piece.length_m();
  o.measured_m += len;
  o.record.end_ns = piece.end_ns;
  o.uncertainty_end_m = piece.uncertainty_m;
  summary.charged_m[evidence_index(piece.evidence)] += len;
  const bool joins = !o.path.empty() && o.path.back().key == piece.piece.key &&
                     std::abs(o.path.back().to_along_m - piece.piece.from_along_m) < kJoin_m &&
                     (o.path.back().to_along_m >= o.path.back().from_along_m) ==
                         (piece.piece.to_along_m >= piece.piece.from_along_m);
  if (joins)
    o.path.back().to_along_m = piece.piece.to_along_m;
  else
    o.path.push_back(piece.piece);
  if (piece.step != o.last_step) {
    const bool first = o.last_step == 0;
    o.fixes += first ? 2 : 1;
    for (std::size_t c = 0; c < 4; ++c) {
      o.failed[c] += (first && (piece.failed_start & kCriteria[c])) ? 1 : 0;
      o.failed[c] += (piece.failed_end & kCriteria[c]) ? 1 : 0;
    }
    o.last_step = piece.step;
  }
}

void TripPricer::start(std::uint32_t zone, const TimedPiece& piece, const tariff::BandAt& band) {
  ZoneState& z = zones_[zone];
  Open& o = z.open;
  o = Open{};
  o.active = true;
  o.visit = z.visit;
  o.minor_per_km = band.minor_per_km;
  o.record.band = band.band;
  o.record.evidence = piece.evidence;
  o.record.start_ns = o.record.end_ns = piece.start_ns;
  o.uncertainty_start_m = piece.uncertainty_m;
  o.crossings = std::move(z.pending_crossings);
  z.pending_crossings.clear();
  o.exempt_m = z.pending_exempt_m;
  z.pending_exempt_m = 0.0;
}

void TripPricer::close(std::uint32_t zone, DailyLedger& ledger, TripSummary& summary,
                       std::vector<ChargeRecord>& out) {
  Open& o = zones_[zone].open;
  if (!o.active) return;
  o.active = false;
  o.record.zone = ctx_.zone_ids[zone];
  o.record.status = status_for(o.record.evidence);
  o.record.distance_m = o.record.status == ChargeStatus::LowerBound
                            ? std::max(0.0, o.measured_m - o.uncertainty_start_m - o.uncertainty_end_m)
                            : o.measured_m;
  o.record.amount_minor = amount_minor(o.record.distance_m, o.minor_per_km);
  // Nothing billed (a lower bound of 0 m): evidence in the trip's summary, not a charge line.
  if (!(o.record.distance_m > 0.0)) {
    ++summary.unbilled_stretches;
    summary.unbilled_measured_m += o.measured_m;
    return;
  }
  std::int64_t capped_from = -1;
  emit(zone, o.record, ledger, summary, out, &capped_from);
  out.back().detail_json = detail(o, capped_from);
}

void TripPricer::emit(std::uint32_t zone, ChargeRecord r, DailyLedger& ledger, TripSummary& summary,
                      std::vector<ChargeRecord>& out, std::int64_t* capped_from) {
  r.vehicle = vehicle_;
  r.trip = trip_;
  r.vehicle_class = vehicle_class_;
  r.currency = ctx_.tariff->currency();
  if (r.status != ChargeStatus::Held) {
    const DailyLedger::Key key{zone, ctx_.tariff->local_day(utc_ns_from_gps_ns(r.start_ns))};
    const std::optional<std::int64_t> cap = ctx_.tariff->daily_cap_minor(ctx_.zone_ids[zone], vehicle_class_);
    const std::int64_t so_far = ledger.billed_minor(key);
    if (cap && so_far + r.amount_minor > *cap) {
      *capped_from = r.amount_minor;
      r.amount_minor = std::max<std::int64_t>(0, *cap - so_far);
      r.status = ChargeStatus::Capped;
    }
    ledger.bill(key, r.amount_minor);
    summary.billed_minor += r.amount_minor;
  } else {
    summary.held_minor += r.amount_minor;
  }
  ++summary.records;
  out.push_back(std::move(r));
}

std::string TripPricer::detail(const Open& o, std::int64_t capped_from) const {
  const map::RoadNetwork& net = *ctx_.network;
  nlohmann::json path = nlohmann::json::array(), crossings = nlohmann::json::array(),
                 gaps = nlohmann::json::array();
  for (const map::PathPiece& p : o.path)
    path.push_back({{"segment", net.segment(p.key).id}, {"from_m", p.from_along_m}, {"to_m", p.to_along_m}});
  for (const ZoneEvent& c : o.crossings) {
    const gnss::Geodetic g = ctx_.frame.to_geodetic(c.en_m);
    crossings.push_back({{"kind", c.kind == ZoneEvent::Kind::Enter ? "enter" : "exit"},
                         {"t_ns", c.piece.start_ns},
                         {"lat", g.lat_rad * 180.0 / std::numbers::pi},
                         {"lon", g.lon_rad * 180.0 / std::numbers::pi}});
  }
  for (const PathGap& g : o.gaps) gaps.push_back(gap_json(g));
  nlohmann::json evidence = nlohmann::json::object();
  for (std::size_t c = 0; c < 4; ++c) evidence[criterion_name(kCriteria[c])] = o.failed[c];
  nlohmann::json j = {{"fixes", o.fixes},
                      {"path", path},
                      {"crossings", crossings},
                      {"gaps", gaps},
                      {"evidence", evidence},
                      {"visit", o.visit},
                      {"measured_m", o.measured_m},
                      {"uncertainty_m", {o.uncertainty_start_m, o.uncertainty_end_m}},
                      {"exempt_m", o.exempt_m},
                      {"minor_per_km", o.minor_per_km},
                      {"local_day", ctx_.tariff->local_day(utc_ns_from_gps_ns(o.record.start_ns))}};
  if (capped_from >= 0) j["capped_from_minor"] = capped_from;
  return j.dump();
}

}  // namespace urbantoll::charging
