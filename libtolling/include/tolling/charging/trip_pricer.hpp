// Pricing of one trip: the zone parts of the path split exactly at the tariff's band boundaries
// (time interpolated along each part), a ChargeRecord per contiguous (zone visit, band, evidence)
// stretch, entry fees once per local day, the daily cap across trips, the evidence policies.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tolling/charging/charge_record.hpp"
#include "tolling/charging/charging_context.hpp"
#include "tolling/charging/daily_ledger.hpp"
#include "tolling/charging/path_builder.hpp"
#include "tolling/charging/trip_summary.hpp"
#include "tolling/charging/zone_tracker.hpp"

namespace urbantoll::charging {

class TripPricer {
 public:
  /// The context must outlive the pricer. Records go to `out` as they complete (a key change, a
  /// zone exit, a gap, the trip's end), in the order they complete.
  TripPricer(const ChargingContext& context, std::string vehicle, std::string vehicle_class,
             std::string trip);

  void on_event(const ZoneEvent& event, DailyLedger& ledger, TripSummary& summary,
                std::vector<ChargeRecord>& out);
  /// A gap: attached to the open records, which it closes (their visits end with it).
  void on_gap(const PathGap& gap, DailyLedger& ledger, TripSummary& summary, std::vector<ChargeRecord>& out);
  /// The trip's end: closes every open record.
  void finish(DailyLedger& ledger, TripSummary& summary, std::vector<ChargeRecord>& out);

 private:
  /// The record being accumulated in one zone and what its detail needs.
  struct Open {
    bool active = false;
    ChargeRecord record;
    int visit = 0;
    std::int64_t minor_per_km = 0;
    double measured_m = 0.0, exempt_m = 0.0;
    double uncertainty_start_m = 0.0, uncertainty_end_m = 0.0;
    std::uint64_t last_step = 0;
    int fixes = 0;
    std::array<int, 4> failed{};  // per criterion, counts of fixes
    std::vector<map::PathPiece> path;
    std::vector<ZoneEvent> crossings;
    std::vector<PathGap> gaps;
  };
  /// Per zone: the visit count, the open record, crossings and exempt metres not yet in a record.
  struct ZoneState {
    int visit = 0;
    Open open;
    std::vector<ZoneEvent> pending_crossings;
    double pending_exempt_m = 0.0;
  };

  void on_part(const ZoneEvent& part, DailyLedger& ledger, TripSummary& summary,
               std::vector<ChargeRecord>& out);
  void charge(std::uint32_t zone, const TimedPiece& piece, const tariff::BandAt& band, DailyLedger& ledger,
              TripSummary& summary, std::vector<ChargeRecord>& out);
  void check_entry(std::uint32_t zone, const TimedPiece& piece, DailyLedger& ledger, TripSummary& summary,
                   std::vector<ChargeRecord>& out);
  void start(std::uint32_t zone, const TimedPiece& piece, const tariff::BandAt& band);
  void close(std::uint32_t zone, DailyLedger& ledger, TripSummary& summary, std::vector<ChargeRecord>& out);
  void emit(std::uint32_t zone, ChargeRecord record, DailyLedger& ledger, TripSummary& summary,
            std::vector<ChargeRecord>& out, std::int64_t* capped_from);
  ChargeStatus status_for(Evidence e) const;
  std::string detail(const Open& o, std::int64_t capped_from) const;

  const ChargingContext& ctx_;
  std::string vehicle_, vehicle_class_, trip_;
  std::vector<ZoneState> zones_;
};

/// round half-up(distance_m x minor_per_km / 1000), the amount of one record.
std::int64_t amount_minor(double distance_m, std::int64_t minor_per_km);

}  // namespace urbantoll::charging
