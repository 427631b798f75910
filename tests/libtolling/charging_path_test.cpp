// Tests of the charging's path and zone clipping (no tariff needed): the length inside a square
// zone on a straight road against the analytic value, crossings at the interpolated times, a short
// gap bridged along a turn (path, not chord), long and implausible gaps, one-way streets, the
// standing deadband, evidence classes and the options' validation.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "charging_fixtures.hpp"
#include "tolling/charging/charging_options.hpp"
#include "tolling/charging/fix_evidence.hpp"
#include "tolling/charging/path_builder.hpp"
#include "tolling/charging/zone_tracker.hpp"

namespace {

using urbantoll::charging::ChargeFix;
using urbantoll::charging::ChargingOptions;
using urbantoll::charging::Evidence;
using urbantoll::charging::PathBuilder;
using urbantoll::charging::PathGap;
using urbantoll::charging::TimedPiece;
using urbantoll::charging::ZoneEvent;
using urbantoll::charging::ZoneTracker;
using urbantoll::map::RoadNetwork;
using urbantoll::test::fix_on;
using urbantoll::test::kSecond_ns;
using urbantoll::test::PolygonZones;

constexpr std::int64_t kT0 = 1'456'000'000LL * kSecond_ns;  // GPS ns, early 2026

struct Driven {
  std::vector<TimedPiece> pieces;
  std::vector<PathGap> gaps;
  std::vector<ZoneEvent> events;
  double length(Evidence e) const {
    double s = 0.0;
    for (const auto& p : pieces) s += p.evidence == e ? p.piece.length_m() : 0.0;
    return s;
  }
  double inside(std::uint32_t zone) const {
    double s = 0.0;
    for (const auto& e : events)
      s += e.kind == ZoneEvent::Kind::Part && e.zone == zone ? e.piece.piece.length_m() : 0.0;
    return s;
  }
};

Driven run(const RoadNetwork& net, const PolygonZones& zones, const std::vector<ChargeFix>& fixes,
           const ChargingOptions& o = {}) {
  PathBuilder builder(net, o);
  ZoneTracker tracker(net, zones);
  Driven r;
  for (const ChargeFix& f : fixes) {
    const auto step = builder.add(f);
    if (step.gap) {
      r.gaps.push_back(*step.gap);
      tracker.break_path();
    }
    for (const auto& p : step.pieces) {
      r.pieces.push_back(p);
      tracker.clip(p, r.events);
    }
  }
  return r;
}

// A vehicle at speed_mps along the straight road (segments of 100 m) from east = start to end, a fix
// every second.
std::vector<ChargeFix> drive_east(const RoadNetwork& net, double start_m, double end_m, double speed_mps,
                                  std::int64_t t0 = kT0) {
  std::vector<ChargeFix> fixes;
  for (int i = 0;; ++i) {
    const double x = std::min(start_m + speed_mps * i, end_m);
    const int k = std::min(static_cast<int>(x / 100.0), 9);
    fixes.push_back(fix_on(net, "line:" + std::to_string(k), x - 100.0 * k, t0 + i * kSecond_ns));
    if (x >= end_m) return fixes;
  }
}

TEST(ChargingPath, LengthInsideSquareZoneIsAnalytic) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  // Zone [250.3, 650.7] east: the road crosses it between fixes and inside segments.
  const PolygonZones zones({PolygonZones::box(250.3, -40.0, 650.7, 40.0)});
  const Driven r = run(net, zones, drive_east(net, 0.0, 1000.0, 13.0));
  EXPECT_NEAR(r.length(Evidence::Good), 1000.0, 1e-9);
  EXPECT_NEAR(r.inside(0), 400.4, 1e-6);
  int enters = 0, exits = 0;
  for (const auto& e : r.events) {
    if (e.kind == ZoneEvent::Kind::Enter) {
      ++enters;
      EXPECT_NEAR(e.en_m.x(), 250.3, 1e-6);
      EXPECT_NEAR(static_cast<double>(e.piece.start_ns - kT0) * 1e-9, 250.3 / 13.0, 1e-6);
    }
    if (e.kind == ZoneEvent::Kind::Exit) {
      ++exits;
      EXPECT_NEAR(e.en_m.x(), 650.7, 1e-6);
      EXPECT_NEAR(static_cast<double>(e.piece.start_ns - kT0) * 1e-9, 650.7 / 13.0, 1e-6);
    }
  }
  EXPECT_EQ(enters, 1);
  EXPECT_EQ(exits, 1);
}

TEST(ChargingPath, StartInsideIsNoCrossingAndTwoZones) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones(
      {PolygonZones::box(-10.0, -40.0, 300.0, 40.0), PolygonZones::box(200.0, -40.0, 820.0, 40.0)});
  const Driven r = run(net, zones, drive_east(net, 50.0, 900.0, 11.0));
  EXPECT_NEAR(r.inside(0), 250.0, 1e-6);
  EXPECT_NEAR(r.inside(1), 620.0, 1e-6);
  int crossings[2] = {0, 0};
  for (const auto& e : r.events)
    if (e.kind != ZoneEvent::Kind::Part) ++crossings[e.zone];
  EXPECT_EQ(crossings[0], 1);  // exit only: the trip starts inside
  EXPECT_EQ(crossings[1], 2);
}

TEST(ChargingPath, ShortGapBridgedAlongTheTurnNotTheChord) {
  const RoadNetwork net(urbantoll::test::grid_map(3, 100.0));
  std::vector<ChargeFix> fixes{fix_on(net, "h:0:0", 40.0, kT0), fix_on(net, "h:0:0", 50.0, kT0 + kSecond_ns)};
  for (int i = 2; i < 9; ++i) fixes.push_back(urbantoll::test::unmatched_fix(kT0 + i * kSecond_ns));
  fixes.push_back(fix_on(net, "v:1:0", 50.0, kT0 + 10 * kSecond_ns));  // (100, 50): round the corner
  const PolygonZones zones({PolygonZones::box(60.0, -20.0, 120.0, 30.0)});
  const Driven r = run(net, zones, fixes);
  EXPECT_TRUE(r.gaps.empty());
  EXPECT_NEAR(r.length(Evidence::Good), 10.0, 1e-9);
  EXPECT_NEAR(r.length(Evidence::Bridged), 100.0, 1e-9);  // 50 east + 50 north; the chord is 70.7
  EXPECT_NEAR(r.inside(0), 40.0 + 30.0, 1e-6);
  // Time linear in distance over the bridged step: the corner (50 m of 100) at 1 + 4.5 s.
  int corners = 0;
  for (const auto& p : r.pieces) {
    if (p.evidence == Evidence::Bridged && p.piece.to_along_m == 100.0) {
      EXPECT_EQ(p.end_ns, kT0 + kSecond_ns + 4'500'000'000LL);
      ++corners;
    }
  }
  EXPECT_EQ(corners, 1);
}

TEST(ChargingPath, LongAndImplausibleGapsAreFlaggedNotDriven) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  const std::vector<ChargeFix> fixes{fix_on(net, "line:0", 10.0, kT0),
                                     fix_on(net, "line:0", 20.0, kT0 + kSecond_ns),
                                     urbantoll::test::unmatched_fix(kT0 + 2 * kSecond_ns),
                                     fix_on(net, "line:3", 20.0, kT0 + 121 * kSecond_ns),  // 2 min: too long
                                     fix_on(net, "line:3", 30.0, kT0 + 122 * kSecond_ns),
                                     fix_on(net, "line:9", 90.0, kT0 + 124 * kSecond_ns)};  // 660 m in 2 s
  const Driven r = run(net, zones, fixes);
  ASSERT_EQ(r.gaps.size(), 2u);
  EXPECT_EQ(r.gaps[0].reason, "too_long");
  EXPECT_EQ(r.gaps[0].skipped_fixes, 1);
  EXPECT_EQ(r.gaps[0].from_segment, "line:0");
  EXPECT_EQ(r.gaps[0].to_segment, "line:3");
  EXPECT_EQ(r.gaps[1].reason, "implausible_speed");
  EXPECT_NEAR(r.length(Evidence::Good), 20.0, 1e-9);
  EXPECT_NEAR(r.inside(0), 20.0, 1e-9);
}

TEST(ChargingPath, BridgeLongerThanBridgeMaxIsAGap) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  ChargingOptions o;
  o.bridge_max_m = 300.0;
  const Driven r = run(
      net, zones, {fix_on(net, "line:0", 10.0, kT0), fix_on(net, "line:5", 10.0, kT0 + 30 * kSecond_ns)}, o);
  ASSERT_EQ(r.gaps.size(), 1u);
  EXPECT_EQ(r.gaps[0].reason, "too_far");
  EXPECT_NEAR(r.gaps[0].network_m, 500.0, 1e-9);
  EXPECT_TRUE(r.pieces.empty());
}

TEST(ChargingPath, OneWayForwardOnlyBackwardsIsAGap) {
  const RoadNetwork net(urbantoll::test::grid_map(3, 100.0, {"h:0:0"}));
  const PolygonZones zones({PolygonZones::box(-10.0, -10.0, 210.0, 210.0)});
  const Driven fwd =
      run(net, zones, {fix_on(net, "h:0:0", 10.0, kT0), fix_on(net, "h:0:0", 25.0, kT0 + kSecond_ns)});
  EXPECT_NEAR(fwd.length(Evidence::Good), 15.0, 1e-9);
  // Backwards 15 m in 1 s: the legal way round the block is >= 300 m, beyond 70 m/s x 1 s + 20 m.
  const Driven back =
      run(net, zones, {fix_on(net, "h:0:0", 25.0, kT0), fix_on(net, "h:0:0", 10.0, kT0 + kSecond_ns)});
  EXPECT_TRUE(back.pieces.empty());
  ASSERT_EQ(back.gaps.size(), 1u);
  EXPECT_EQ(back.gaps[0].reason, "implausible_speed");
  // A two-way street backwards is driven.
  const Driven two =
      run(net, zones, {fix_on(net, "v:0:0", 25.0, kT0), fix_on(net, "v:0:0", 10.0, kT0 + kSecond_ns)});
  EXPECT_NEAR(two.length(Evidence::Good), 15.0, 1e-9);
}

TEST(ChargingPath, StandingJitterIsNotDriven) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  std::vector<ChargeFix> fixes;
  for (int i = 0; i < 200; ++i)  // +-1.2 m around 50 m for 200 s
    fixes.push_back(fix_on(net, "line:2", 50.0 + ((i * 7) % 5 - 2) * 0.6, kT0 + i * kSecond_ns));
  fixes.push_back(fix_on(net, "line:2", 80.0, kT0 + 200 * kSecond_ns));
  const Driven r = run(net, zones, fixes);
  EXPECT_TRUE(r.gaps.empty());
  // The charged position stays at the first fix (48.8 m: the jitter spans 2.4 m < 3 m) until the
  // vehicle moves off to 80 m.
  EXPECT_NEAR(r.length(Evidence::Good), 80.0 - 48.8, 1e-9);
  EXPECT_EQ(r.pieces.size(), 1u);
}

// A 2-vehicle London run was charged 934 m for 706 m driven: stopped on a roundabout, each fix a
// metre behind the last was reached forwards, round the whole loop (ChargingOptions::detour_max_hop_m).
TEST(ChargingPath, JitterBehindOnARoundaboutIsNotALoop) {
  const RoadNetwork net(urbantoll::test::one_way_ring(15.0));  // a 60 m loop
  const PolygonZones zones({PolygonZones::box(-10.0, -10.0, 30.0, 30.0)});
  std::vector<ChargeFix> fixes;
  for (int i = 0; i < 60; ++i)  // stopped at 8 m, +-1.5 m
    fixes.push_back(fix_on(net, "ring:0", 8.0 + ((i * 7) % 5 - 2) * 0.75, kT0 + i * kSecond_ns));
  fixes.push_back(fix_on(net, "ring:1", 5.0, kT0 + 61 * kSecond_ns));  // drives on round the corner
  const Driven r = run(net, zones, fixes);
  EXPECT_TRUE(r.gaps.empty());
  // From where the last jitter left it (6.5 .. 9.5 m on ring:0) to 5 m on ring:1: under 15 m.
  EXPECT_LT(r.length(Evidence::Good), 15.0);
  EXPECT_GT(r.length(Evidence::Good), 9.0);
  ChargingOptions off;
  off.detour_max_hop_m = 0.0;  // the rule off: loops charged, the test can fail
  EXPECT_GT(run(net, zones, fixes, off).length(Evidence::Good), 500.0);
}

// A parked vehicle's matched position wanders +-2.5 m, beyond the deadband: with the tracking
// filter's speed (below ChargingOptions::stopped_speed_mps) the wander is not driven.
TEST(ChargingPath, StoppedSpeedHoldsAWanderingPosition) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  std::vector<ChargeFix> fixes;
  for (int i = 0; i < 100; ++i) {
    fixes.push_back(fix_on(net, "line:2", 50.0 + ((i * 7) % 5 - 2) * 1.25, kT0 + i * kSecond_ns));
    fixes.back().speed_mps = 0.1;
  }
  fixes.push_back(fix_on(net, "line:2", 90.0, kT0 + 101 * kSecond_ns));
  fixes.back().speed_mps = 8.0;
  const Driven held = run(net, zones, fixes);
  EXPECT_NEAR(held.length(Evidence::Good), 90.0 - fixes.front().along_m, 1e-9);
  for (auto& f : fixes) f.speed_mps = std::numeric_limits<double>::quiet_NaN();  // speed unknown
  EXPECT_GT(run(net, zones, fixes).length(Evidence::Good), 100.0) << "the wander, charged without a speed";
}

// Poor fixes fall 10-20 m behind while the vehicle drives on: each back-and-forth was charged both
// ways. Against the filter's velocity at both fixes, the step waits (ChargingOptions::reverse_speed_mps).
TEST(ChargingPath, AlongTrackNoiseAgainstTheVelocityIsNotDrivenTwice) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  std::vector<ChargeFix> fixes;
  const double along[] = {0.0, 10.0, 20.0, 12.0, 40.0, 50.0};  // the 4th fix 18 m behind the truth
  for (int i = 0; i < 6; ++i) {
    fixes.push_back(fix_on(net, "line:3", along[i], kT0 + i * kSecond_ns));
    fixes.back().speed_mps = 10.0;
    fixes.back().vel_e_mps = 10.0;  // east, the segment's direction
    fixes.back().vel_n_mps = 0.0;
  }
  EXPECT_NEAR(run(net, zones, fixes).length(Evidence::Good), 50.0, 1e-9);
  ChargingOptions off;
  off.reverse_speed_mps = 1e9;  // the rule off: 8 m back and 28 m forth charged
  EXPECT_NEAR(run(net, zones, fixes, off).length(Evidence::Good), 66.0, 1e-9);
  // A U-turn: slow through zero, then driving west; the step after it is charged.
  std::vector<ChargeFix> uturn{fixes[0], fixes[1], fixes[2]};
  ChargeFix slow = fix_on(net, "line:3", 21.0, kT0 + 3 * kSecond_ns);
  slow.speed_mps = 0.8;
  slow.vel_e_mps = -0.8;
  slow.vel_n_mps = 0.0;
  ChargeFix west = fix_on(net, "line:3", 11.0, kT0 + 4 * kSecond_ns);
  west.speed_mps = 10.0;
  west.vel_e_mps = -10.0;
  west.vel_n_mps = 0.0;
  uturn.push_back(slow);
  uturn.push_back(west);
  // 0 -> 20, the 1 m on to 21 within the deadband (the position stays at 20), 20 -> 11 west.
  EXPECT_NEAR(run(net, zones, uturn).length(Evidence::Good), 20.0 + 9.0, 1e-9);
}

TEST(ChargingPath, DegradedEvidenceAndCriteria) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const PolygonZones zones({PolygonZones::box(0.0, -40.0, 1000.0, 40.0)});
  ChargeFix bad = fix_on(net, "line:0", 30.0, kT0 + kSecond_ns);
  bad.hpl_m = 40.0;
  bad.nsat = 4;
  const Driven r =
      run(net, zones,
          {fix_on(net, "line:0", 10.0, kT0), bad, fix_on(net, "line:0", 50.0, kT0 + 2 * kSecond_ns),
           fix_on(net, "line:0", 70.0, kT0 + 3 * kSecond_ns)});
  EXPECT_NEAR(r.length(Evidence::Degraded), 40.0, 1e-9);  // both steps touching the bad fix
  EXPECT_NEAR(r.length(Evidence::Good), 20.0, 1e-9);
  ASSERT_EQ(r.pieces.size(), 3u);
  EXPECT_EQ(r.pieces[0].failed_end, urbantoll::charging::kHpl | urbantoll::charging::kNsat);
  EXPECT_DOUBLE_EQ(r.pieces[0].uncertainty_m, 40.0);
  ChargingOptions o;
  ChargeFix los = fix_on(net, "line:0", 1.0, kT0);
  los.trench_los = 2;
  EXPECT_TRUE(urbantoll::charging::assess(los, o).good());  // disabled by default
  o.min_trench_los = 3;
  EXPECT_EQ(urbantoll::charging::assess(los, o).failed, urbantoll::charging::kTrenchLos);
  los.trench_los = -1;
  EXPECT_TRUE(urbantoll::charging::assess(los, o).good());  // unknown never fails
  los.hpl_m = 0.0;
  EXPECT_EQ(urbantoll::charging::assess(los, o).failed, urbantoll::charging::kHpl);  // unknown HPL fails
}

TEST(ChargingPath, OptionsValidate) {
  ChargingOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.bridge_max_s = 400.0;  // not below the trip silence
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("bridge_max_s"), std::string::npos);
  o = {};
  o.max_speed_mps = 0.0;
  EXPECT_FALSE(o.validate().empty());
  urbantoll::charging::EvidencePolicy p{};
  EXPECT_TRUE(urbantoll::charging::parse_evidence_policy("hold", p));
  EXPECT_EQ(p, urbantoll::charging::EvidencePolicy::Hold);
  EXPECT_FALSE(urbantoll::charging::parse_evidence_policy("maybe", p));
  const RoadNetwork net(urbantoll::test::straight_road(2, 100.0));
  EXPECT_THROW(PathBuilder(net, o), std::invalid_argument);
}

}  // namespace
