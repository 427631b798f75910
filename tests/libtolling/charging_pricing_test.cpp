// Tests of the charging's pricing through VehicleCharger/Charger on a straight
// road crossing a square zone: the charged distance and amount, the exact split
// at a band boundary, entry fees once per day, the daily cap across trips,
// trips closed by silence, the degraded-evidence policies, exempt segments,
// gaps in a record's detail, and duplicate / out-of-order fixes counted.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "charging_fixtures.hpp"
#include "gnss/time/gnss_time.hpp"
#include "tolling/charging/charger.hpp"
#include "tolling/charging/charging_context.hpp"
#include "tolling/charging/vehicle_charger.hpp"
#include "tolling/map/osm_import.hpp"
#include "tolling/tariff/tariff.hpp"
#include "tolling/zones/zone_set.hpp"

namespace {

using urbantoll::charging::ChargeFix;
using urbantoll::charging::ChargeOutput;
using urbantoll::charging::ChargeRecord;
using urbantoll::charging::ChargeStatus;
using urbantoll::charging::ChargingOptions;
using urbantoll::charging::Evidence;
using urbantoll::charging::EvidencePolicy;
using urbantoll::charging::FixOutcome;
using urbantoll::charging::VehicleCharger;
using urbantoll::map::RoadNetwork;
using urbantoll::test::fix_on;
using urbantoll::test::kSecond_ns;
using urbantoll::test::PolygonZones;

constexpr double kZoneFrom_m = 250.3,
                 kZoneTo_m = 650.7;  // the zone's east edges across the road

// GPS ns of a UTC wall-clock time on Monday 2026-03-02.
std::int64_t gps_ns(int hour, int minute, double second) {
  return urbantoll::gnss::gps_from_utc({2026, 3, 2, hour, minute, second}).to_ns();
}

std::string tariff_json(const std::string& class_rules, const std::string& exempt = "[]") {
  return R"({"currency": "GBP", "time": {"utc_offset_min": 0, "dst": "none"},
    "default_vehicle_class": "car", "vehicle_classes": {"car": {}},
    "zones": {"Z": {"classes": {"car": )" +
         class_rules + R"(}}}, "exempt_roads": {"segment_ids": )" + exempt + "}}";
}

const std::string kAllDay =
    R"({"bands": [{"id": "all", "days": ["weekday", "saturday", "sunday", "holiday"], "from": "00:00", "to": "24:00", "minor_per_km": 100}]})";

struct Scene {
  std::shared_ptr<const urbantoll::charging::ChargingContext> ctx;
  std::shared_ptr<const RoadNetwork> net;
};

Scene setup(const std::string& tariff, const ChargingOptions& o = {}) {
  auto net = std::make_shared<const RoadNetwork>(urbantoll::test::straight_road(10, 100.0));
  auto zones = std::make_shared<const PolygonZones>(
      std::vector<std::vector<Eigen::Vector2d>>{PolygonZones::box(kZoneFrom_m, -40.0, kZoneTo_m, 40.0)});
  auto t =
      std::make_shared<const urbantoll::tariff::Tariff>(urbantoll::tariff::Tariff::parse(tariff, "test"));
  return {urbantoll::charging::make_charging_context(net, zones, {"Z"}, t, o), net};
}

// Fixes every second at speed_mps east from 0 to 1000 m, starting at t0; hpl
// per fix.
std::vector<ChargeFix> drive(const RoadNetwork& net, std::int64_t t0, double speed_mps, double hpl_m = 5.0) {
  std::vector<ChargeFix> fixes;
  for (int i = 0;; ++i) {
    const double x = std::min(speed_mps * i, 1000.0);
    const int k = std::min(static_cast<int>(x / 100.0), 9);
    fixes.push_back(fix_on(net, "line:" + std::to_string(k), x - 100.0 * k, t0 + i * kSecond_ns));
    fixes.back().hpl_m = hpl_m;
    if (x >= 1000.0) return fixes;
  }
}

ChargeOutput run_trip(VehicleCharger& v, const std::vector<ChargeFix>& fixes, bool close = true) {
  ChargeOutput out;
  for (const ChargeFix& f : fixes) v.add(f, out);
  if (close) v.close(out);
  return out;
}

double charged_m(const ChargeOutput& out) {
  double s = 0.0;
  for (const ChargeRecord& r : out.records) s += r.distance_m;
  return s;
}

TEST(ChargingPricing, DistanceInsideZoneAmountAndDetail) {
  const Scene s = setup(tariff_json(kAllDay));
  VehicleCharger v(s.ctx, "car-1");
  const std::int64_t t0 = gps_ns(10, 15, 0.0);
  const ChargeOutput out = run_trip(v, drive(*s.net, t0, 13.0));
  ASSERT_EQ(out.records.size(), 1u);
  const ChargeRecord& r = out.records[0];
  EXPECT_NEAR(r.distance_m, kZoneTo_m - kZoneFrom_m, 1e-6);
  EXPECT_EQ(r.amount_minor, 40);  // 400.4 m x 100 / km = 40.04
  EXPECT_EQ(r.currency, "GBP");
  EXPECT_EQ(r.zone, "Z");
  EXPECT_EQ(r.band, "all");
  EXPECT_EQ(r.vehicle_class, "car");
  EXPECT_EQ(r.trip, "2026-03-02T10:15:00Z");
  EXPECT_EQ(r.evidence, Evidence::Good);
  EXPECT_EQ(r.status, ChargeStatus::Charged);
  EXPECT_NEAR(static_cast<double>(r.start_ns - t0) * 1e-9, kZoneFrom_m / 13.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(r.end_ns - t0) * 1e-9, kZoneTo_m / 13.0, 1e-6);
  const auto d = nlohmann::json::parse(r.detail_json);
  ASSERT_EQ(d["crossings"].size(), 2u);
  EXPECT_EQ(d["crossings"][0]["kind"], "enter");
  EXPECT_EQ(d["crossings"][1]["kind"], "exit");
  EXPECT_NEAR(d["crossings"][0]["lat"].get<double>(), 51.5, 1e-4);
  EXPECT_EQ(d["path"].size(), 5u);  // line:2 (part) .. line:6 (part)
  EXPECT_EQ(d["path"][0]["segment"], "line:2");
  EXPECT_NEAR(d["path"][0]["from_m"].get<double>(), 50.3, 1e-6);
  EXPECT_EQ(d["fixes"].get<int>(),
            33);  // fixes at 247 .. 663 m: steps from 19 to 51 s
  ASSERT_EQ(out.trips.size(), 1u);
  EXPECT_NEAR(out.trips[0].charged_m[0], 400.4, 1e-6);
  EXPECT_NEAR(out.trips[0].driven_m[0], 1000.0, 1e-4);  // the fixes' lat/lon round trip: < 0.1 mm
  EXPECT_EQ(out.trips[0].billed_minor, 40);
}

TEST(ChargingPricing, BandBoundarySplitsExactlyAtTheInterpolatedPosition) {
  const Scene s = setup(tariff_json(
      R"({"bands": [{"id": "early", "days": ["weekday"], "from": "00:00", "to": "08:00", "minor_per_km": 100},
                    {"id": "peak", "days": ["weekday"], "from": "08:00", "to": "24:00", "minor_per_km": 300}]})"));
  VehicleCharger v(s.ctx, "car-1");
  // From east 0 at 07:59:40 at 13 m/s: 08:00:00 is at 260 m, inside the zone
  // (250.3 .. 650.7 m).
  const ChargeOutput out = run_trip(v, drive(*s.net, gps_ns(7, 59, 40.0), 13.0));
  ASSERT_EQ(out.records.size(), 2u);
  EXPECT_EQ(out.records[0].band, "early");
  EXPECT_NEAR(out.records[0].distance_m, 260.0 - kZoneFrom_m, 1e-6);
  EXPECT_EQ(out.records[0].end_ns, gps_ns(8, 0, 0.0));
  EXPECT_EQ(out.records[1].band, "peak");
  EXPECT_EQ(out.records[1].start_ns, gps_ns(8, 0, 0.0));
  EXPECT_NEAR(out.records[1].distance_m, kZoneTo_m - 260.0, 1e-6);
  EXPECT_EQ(out.records[1].amount_minor, 117);  // 390.7 m x 300 / km = 117.21
  EXPECT_EQ(out.records[0].amount_minor, 1);    // 9.7 m x 100 / km = 0.97
}

TEST(ChargingPricing, EntryFeeOncePerDayAndDailyCapAcrossTrips) {
  const Scene s = setup(tariff_json(
      R"({"bands": [{"id": "all", "days": ["weekday"], "from": "00:00", "to": "24:00", "minor_per_km": 300}],
          "entry_fee_minor": 50, "daily_cap_minor": 300})"));
  urbantoll::charging::Charger charger(s.ctx);
  ChargeOutput out;
  // Three trips 20 min apart: each 400.4 m x 300 / km = 120; entry 50 on the
  // first only.
  for (int trip = 0; trip < 3; ++trip) {
    const std::int64_t t0 = gps_ns(9, 20 * trip, 0.0);
    EXPECT_EQ(charger.tick(t0, out),
              trip == 0 ? 0 : 1);  // the previous trip closes after silence
    for (const ChargeFix& f : drive(*s.net, t0, 13.0)) charger.add("car-1", f, out);
  }
  charger.close_all(out);
  ASSERT_EQ(out.records.size(), 4u);
  EXPECT_EQ(out.records[0].evidence, Evidence::Entry);
  EXPECT_EQ(out.records[0].amount_minor, 50);
  EXPECT_EQ(out.records[0].distance_m, 0.0);
  EXPECT_EQ(out.records[0].band, "entry");
  EXPECT_EQ(out.records[1].amount_minor, 120);  // 170 so far
  EXPECT_EQ(out.records[1].status, ChargeStatus::Charged);
  EXPECT_EQ(out.records[2].amount_minor, 120);  // 290
  EXPECT_EQ(out.records[2].status, ChargeStatus::Charged);
  EXPECT_EQ(out.records[3].amount_minor, 10);  // crosses the cap of 300
  EXPECT_EQ(out.records[3].status, ChargeStatus::Capped);
  EXPECT_EQ(nlohmann::json::parse(out.records[3].detail_json)["capped_from_minor"].get<int>(), 120);
  EXPECT_EQ(out.records[1].trip, "2026-03-02T09:00:00Z");
  EXPECT_EQ(out.records[2].trip, "2026-03-02T09:20:00Z");
  EXPECT_EQ(out.records[3].trip, "2026-03-02T09:40:00Z");
  EXPECT_EQ(charger.counters().trips, 3u);
  EXPECT_EQ(charger.counters().records, 4u);
}

TEST(ChargingPricing, CapReachedGivesZeroCappedRecordsAndNextDayResets) {
  const Scene s = setup(tariff_json(
      R"({"bands": [{"id": "all", "days": ["weekday"], "from": "00:00", "to": "24:00", "minor_per_km": 300}],
          "daily_cap_minor": 120})"));
  VehicleCharger v(s.ctx, "car-1");
  ChargeOutput out = run_trip(v, drive(*s.net, gps_ns(9, 0, 0.0), 13.0));
  const ChargeOutput second = run_trip(v, drive(*s.net, gps_ns(10, 0, 0.0), 13.0));
  ASSERT_EQ(out.records.size(), 1u);
  EXPECT_EQ(out.records[0].amount_minor, 120);
  EXPECT_EQ(out.records[0].status,
            ChargeStatus::Charged);  // exactly at the cap: not reduced
  ASSERT_EQ(second.records.size(), 1u);
  EXPECT_EQ(second.records[0].amount_minor, 0);
  EXPECT_EQ(second.records[0].status, ChargeStatus::Capped);
  // Tuesday: a new local day, a new cap.
  const std::int64_t tuesday = gps_ns(9, 0, 0.0) + 24 * 3600 * kSecond_ns;
  const ChargeOutput third = run_trip(v, drive(*s.net, tuesday, 13.0));
  ASSERT_EQ(third.records.size(), 1u);
  EXPECT_EQ(third.records[0].amount_minor, 120);
}

TEST(ChargingPricing, DegradedPolicies) {
  const double measured = kZoneTo_m - kZoneFrom_m;
  for (const EvidencePolicy p : {EvidencePolicy::Charge, EvidencePolicy::LowerBound, EvidencePolicy::Hold}) {
    ChargingOptions o;
    o.degraded_policy = p;
    // Degraded by the fixes' own evidence (HPL 40 m): the fix-step path. The decoded path grades
    // by the route's certainty, certain here (tests/libtolling/route_decoder_test.cpp).
    o.path_method = urbantoll::charging::PathMethod::FixSteps;
    const Scene s = setup(tariff_json(kAllDay), o);
    VehicleCharger v(s.ctx, "car-1");
    const ChargeOutput out = run_trip(v, drive(*s.net, gps_ns(11, 0, 0.0), 13.0, 40.0));  // HPL 40 > 25
    ASSERT_EQ(out.records.size(), 1u) << to_string(p);
    const ChargeRecord& r = out.records[0];
    EXPECT_EQ(r.evidence, Evidence::Degraded);
    const auto d = nlohmann::json::parse(r.detail_json);
    EXPECT_EQ(d["evidence"]["hpl"].get<int>(), 33);
    EXPECT_NEAR(d["measured_m"].get<double>(), measured, 1e-6);
    if (p == EvidencePolicy::Charge) {
      EXPECT_EQ(r.status, ChargeStatus::Charged);
      EXPECT_NEAR(r.distance_m, measured, 1e-6);
      EXPECT_EQ(out.trips[0].billed_minor, 40);
    } else if (p == EvidencePolicy::LowerBound) {
      EXPECT_EQ(r.status, ChargeStatus::LowerBound);
      EXPECT_NEAR(r.distance_m, measured - 40.0 - 40.0,
                  1e-6);              // HPL at both ends
      EXPECT_EQ(r.amount_minor, 32);  // 320.4 m x 100 / km
    } else {
      EXPECT_EQ(r.status, ChargeStatus::Held);
      EXPECT_EQ(r.amount_minor, 40);
      EXPECT_EQ(out.trips[0].billed_minor, 0);
      EXPECT_EQ(out.trips[0].held_minor, 40);
    }
  }
}

TEST(ChargingPricing, AStretchBilledNothingIsNoChargeLine) {
  // Degraded by the fixes' HPL of 250 m (the fix-step path): lower_bound deducts 250 m at both
  // ends of the 400.4 m inside, nothing is left to bill: no 0 m row, the stretch in the summary.
  ChargingOptions o;
  o.path_method = urbantoll::charging::PathMethod::FixSteps;
  const Scene s = setup(tariff_json(kAllDay), o);
  VehicleCharger v(s.ctx, "car-1");
  const ChargeOutput out = run_trip(v, drive(*s.net, gps_ns(11, 0, 0.0), 13.0, 250.0));
  EXPECT_TRUE(out.records.empty());
  ASSERT_EQ(out.trips.size(), 1u);
  EXPECT_EQ(out.trips[0].unbilled_stretches, 1);
  EXPECT_NEAR(out.trips[0].unbilled_measured_m, kZoneTo_m - kZoneFrom_m, 1e-6);
  EXPECT_EQ(out.trips[0].records, 0);
}

TEST(ChargingPricing, ExemptSegmentChargesNothing) {
  const Scene s = setup(tariff_json(kAllDay, R"(["line:4"])"));
  VehicleCharger v(s.ctx, "car-1");
  const ChargeOutput out = run_trip(v, drive(*s.net, gps_ns(12, 0, 0.0), 13.0));
  EXPECT_NEAR(charged_m(out), kZoneTo_m - kZoneFrom_m - 100.0, 1e-6);
  ASSERT_EQ(out.trips.size(), 1u);
  EXPECT_NEAR(out.trips[0].exempt_m, 100.0, 1e-6);
  double exempt_in_detail = 0.0;
  for (const auto& r : out.records)
    exempt_in_detail += nlohmann::json::parse(r.detail_json)["exempt_m"].get<double>();
  EXPECT_NEAR(exempt_in_detail, 100.0, 1e-6);
}

TEST(ChargingPricing, LongGapInsideZoneIsNotChargedAndShowsInTheDetail) {
  const Scene s = setup(tariff_json(kAllDay));
  VehicleCharger v(s.ctx, "car-1");
  std::vector<ChargeFix> fixes = drive(*s.net, gps_ns(13, 0, 0.0), 10.0);
  // Fixes at 300 .. 600 m lost for longer than bridge_max_s: shift the later
  // ones by 90 s.
  std::vector<ChargeFix> gapped;
  for (ChargeFix f : fixes) {
    const double x = 10.0 * static_cast<double>(f.time_ns - fixes[0].time_ns) * 1e-9;
    if (x > 300.0 && x < 600.0) continue;
    if (x >= 600.0) f.time_ns += 90 * kSecond_ns;
    gapped.push_back(f);
  }
  const ChargeOutput out = run_trip(v, gapped);
  ASSERT_EQ(out.trips.size(), 1u);
  ASSERT_EQ(out.trips[0].gaps.size(), 1u);
  EXPECT_EQ(out.trips[0].gaps[0].reason, "too_long");
  EXPECT_NEAR(charged_m(out), (300.0 - kZoneFrom_m) + (kZoneTo_m - 600.0), 1e-4);
  ASSERT_EQ(out.records.size(), 2u);
  EXPECT_EQ(nlohmann::json::parse(out.records[0].detail_json)["gaps"].size(), 1u);
}

TEST(ChargingPricing, DuplicatesOutOfOrderAndUnmatchedAreCounted) {
  const Scene s = setup(tariff_json(kAllDay));
  urbantoll::charging::Charger charger(s.ctx);
  ChargeOutput out;
  const std::vector<ChargeFix> fixes = drive(*s.net, gps_ns(14, 0, 0.0), 13.0);
  for (std::size_t i = 0; i < fixes.size(); ++i) {
    EXPECT_EQ(charger.add("car-1", fixes[i], out), FixOutcome::Used);
    if (i == 10) {
      EXPECT_EQ(charger.add("car-1", fixes[i], out), FixOutcome::Duplicate);
    }
    if (i == 20) {
      EXPECT_EQ(charger.add("car-1", fixes[5], out), FixOutcome::OutOfOrder);
    }
  }
  ChargeFix lost = urbantoll::test::unmatched_fix(fixes.back().time_ns + kSecond_ns);
  EXPECT_EQ(charger.add("car-1", lost, out), FixOutcome::Unmatched);
  charger.close_all(out);
  EXPECT_EQ(charger.counters().fixes_used, fixes.size());
  EXPECT_EQ(charger.counters().rejected_duplicate, 1u);
  EXPECT_EQ(charger.counters().rejected_out_of_order, 1u);
  EXPECT_EQ(charger.counters().fixes_unmatched, 1u);
  EXPECT_NEAR(charged_m(out), kZoneTo_m - kZoneFrom_m,
              1e-6);  // the rejected changed nothing
  ASSERT_EQ(out.trips.size(), 1u);
  EXPECT_EQ(out.trips[0].fixes, static_cast<int>(fixes.size()) + 1);
  EXPECT_EQ(out.trips[0].unmatched, 1);
}

// A route on the real London test map across the real CCZ boundary, driven at 8 m/s with a fix a
// second: the charged distance equals the path's length inside the zone sampled every 5 cm.
TEST(ChargingPricing, LondonRouteAcrossTheCongestionChargeZone) {
  const std::string data(URBANTOLL_TEST_DATA);
  auto net = std::make_shared<const RoadNetwork>(
      urbantoll::map::load_osm(data + "/osm-london-st-georges/st_georges_cycletrack.osm"));
  const auto set = urbantoll::zones::ZoneSet::load(data + "/zones/london-ccz/london-ccz.json");
  ASSERT_EQ(set.zones().size(), 1u);
  const std::string id = set.zones()[0].id;
  const std::string tariff = R"({"currency": "GBP", "time": {"utc_offset_min": 0, "dst": "eu"},
    "default_vehicle_class": "car", "vehicle_classes": {"car": {}}, "zones": {")" +
                             id + R"(": {"classes": {"car": )" + kAllDay + "}}}}";
  const auto ctx = urbantoll::charging::make_charging_context(
      net, set,
      std::make_shared<const urbantoll::tariff::Tariff>(urbantoll::tariff::Tariff::parse(tariff, "t")), {});
  // The first random pair whose route (0.5 .. 3 km) runs both inside and outside the zone.
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::uint32_t> key(
      0, static_cast<std::uint32_t>(net->map().segments.size() - 1));
  std::vector<urbantoll::map::PathPiece> path;
  double expected_m = 0.0, total_m = 0.0;
  for (int i = 0; i < 5000 && path.empty(); ++i) {
    const auto p = net->route_path({key(rng), 0.0}, {key(rng), 0.0}, 3000.0);
    if (!p) continue;
    double inside = 0.0, len = 0.0;
    for (const auto& piece : *p) {
      const double l = piece.length_m();
      const double dir = piece.to_along_m >= piece.from_along_m ? 1.0 : -1.0;
      for (double s = 0.025; s < l; s += 0.05)
        inside +=
            ctx->zones->contains(0, net->point_en(piece.key, piece.from_along_m + dir * s)) ? 0.05 : 0.0;
      len += l;
    }
    if (len > 500.0 && inside > 50.0 && inside < len - 50.0) {
      path = *p;
      expected_m = inside;
      total_m = len;
    }
  }
  ASSERT_FALSE(path.empty()) << "no route across the CCZ boundary on the test map";
  VehicleCharger v(ctx, "car-1");
  ChargeOutput out;
  const std::int64_t t0 = gps_ns(10, 0, 0.0);
  double base = 0.0;
  std::size_t k = 0;
  for (int i = 0;; ++i) {
    const double s_m = std::min(8.0 * i, total_m);
    while (k + 1 < path.size() && base + path[k].length_m() < s_m) base += path[k++].length_m();
    const auto& pc = path[k];
    const double dir = pc.to_along_m >= pc.from_along_m ? 1.0 : -1.0;
    v.add(fix_on(*net, net->segment(pc.key).id, pc.from_along_m + dir * (s_m - base), t0 + i * kSecond_ns),
          out);
    if (s_m >= total_m) break;
  }
  v.close(out);
  ASSERT_EQ(out.trips.size(), 1u);
  EXPECT_TRUE(out.trips[0].gaps.empty());
  EXPECT_NEAR(out.trips[0].driven_m[0], total_m, 1e-3);  // positions through lat/lon: 0.01 mm each
  EXPECT_GE(out.trips[0].crossings, 1);
  EXPECT_NEAR(charged_m(out), expected_m, 0.1 * (1 + out.trips[0].crossings));
}

}  // namespace
