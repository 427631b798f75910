// Tests of the route decoder and the decoded charged path: noisy fixes on a straight road give the
// driven length (no back-and-forth), a U-turn, a service road 5 m beside the main road, a one-way
// street, a roundabout driven round, a 30 s gap bridged, a gap too long, a vehicle that parks and
// leaves, settlement within a few epochs, directed route distances and the options' validation.
#include "tolling/matching/route_decoder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "charging_fixtures.hpp"
#include "tolling/charging/decoded_path.hpp"

namespace {

using urbantoll::charging::ChargeFix;
using urbantoll::charging::ChargingOptions;
using urbantoll::charging::DecodedPath;
using urbantoll::charging::Evidence;
using urbantoll::charging::PathGap;
using urbantoll::charging::PathStep;
using urbantoll::charging::TimedPiece;
using urbantoll::map::CityMap;
using urbantoll::map::LocalFrame;
using urbantoll::map::RoadNetwork;
using urbantoll::matching::directed_route_m;
using urbantoll::matching::RouteDecoderOptions;
using urbantoll::matching::RouteState;
using urbantoll::test::kSecond_ns;
using urbantoll::test::place_fix;

constexpr std::int64_t kT0 = 1'456'000'000LL * kSecond_ns;

struct Decoded {
  std::vector<TimedPiece> pieces;
  std::vector<PathGap> gaps;
  std::size_t most_held = 0;
  double length(Evidence e) const {
    double s = 0.0;
    for (const auto& p : pieces) s += p.evidence == e ? p.piece.length_m() : 0.0;
    return s;
  }
  double length() const {
    double s = 0.0;
    for (const auto& p : pieces) s += p.piece.length_m();
    return s;
  }
  double on(const RoadNetwork& net, const std::string& prefix) const {
    double s = 0.0;
    for (const auto& p : pieces)
      s += net.segment(p.piece.key).id.rfind(prefix, 0) == 0 ? p.piece.length_m() : 0.0;
    return s;
  }
};

Decoded decode(const RoadNetwork& net, const std::vector<ChargeFix>& fixes, const ChargingOptions& o = {}) {
  const LocalFrame frame(net.map().origin);
  DecodedPath path(net, frame, o);
  Decoded r;
  std::vector<PathStep> steps;
  const auto take = [&] {
    for (const PathStep& s : steps) {
      if (s.gap) r.gaps.push_back(*s.gap);
      r.pieces.insert(r.pieces.end(), s.pieces.begin(), s.pieces.end());
    }
    steps.clear();
  };
  for (const ChargeFix& f : fixes) {
    path.add(f, steps);
    r.most_held = std::max(r.most_held, path.held());
    take();
  }
  path.finish(steps);
  take();
  return r;
}

/// A fix at map point `en_m` with velocity `v` (east, north) and good evidence.
ChargeFix fix_at(const RoadNetwork& net, const Eigen::Vector2d& en_m, std::int64_t t_ns,
                 const Eigen::Vector2d& v) {
  ChargeFix f;
  f.time_ns = t_ns;
  f.valid = true;
  f.hpl_m = 5.0;
  f.nsat = 9;
  f.vel_e_mps = v.x();
  f.vel_n_mps = v.y();
  f.speed_mps = v.norm();
  place_fix(net, en_m, f);
  return f;
}

/// Fixes along a polyline of map points at speed_mps, one a second, each moved by Gaussian noise
/// of sigma_m (fixed seed) and `right_m` to the right of the direction of travel.
std::vector<ChargeFix> drive(const RoadNetwork& net, const std::vector<Eigen::Vector2d>& route,
                             double speed_mps, double sigma_m, double right_m = 1.6, std::int64_t t0 = kT0,
                             unsigned seed = 7) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_m);
  std::vector<ChargeFix> out;
  double s = 0.0, total = 0.0;
  for (std::size_t k = 0; k + 1 < route.size(); ++k) total += (route[k + 1] - route[k]).norm();
  for (int i = 0;; ++i) {
    s = std::min(speed_mps * i, total);
    double rest = s;
    std::size_t k = 0;
    while (k + 2 < route.size() && rest > (route[k + 1] - route[k]).norm()) {
      rest -= (route[k + 1] - route[k]).norm();
      ++k;
    }
    const Eigen::Vector2d u = (route[k + 1] - route[k]).normalized();
    const Eigen::Vector2d p = route[k] + rest * u + right_m * Eigen::Vector2d(u.y(), -u.x()) +
                              Eigen::Vector2d(noise(rng), noise(rng));
    const bool end = s >= total;
    out.push_back(
        fix_at(net, p, t0 + i * kSecond_ns, end ? Eigen::Vector2d::Zero() : Eigen::Vector2d(speed_mps * u)));
    if (end) return out;
  }
}

TEST(RouteDecoder, NoisyFixesOnAStraightRoadGiveTheDrivenLength) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  const auto fixes = drive(net, {{20, 0}, {920, 0}}, 12.0, 3.0);
  const Decoded d = decode(net, fixes);
  EXPECT_TRUE(d.gaps.empty());
  // From the first fix's projection to the last's: 900 m up to the end fixes' along-track noise.
  EXPECT_NEAR(d.length(), 900.0, 8.0);
  for (const auto& p : d.pieces) EXPECT_GE(p.piece.to_along_m, p.piece.from_along_m) << "driven east only";
  EXPECT_LE(d.most_held, 6u) << "settles within a few epochs on an unambiguous road";
}

TEST(RouteDecoder, WithoutMarginLagAFixMaySettleAsItArrives) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  ChargingOptions o;
  o.route.margin_lag = 0;
  const Decoded d = decode(net, drive(net, {{20, 0}, {920, 0}}, 12.0, 3.0), o);
  EXPECT_TRUE(d.gaps.empty());
  EXPECT_NEAR(d.length(), 900.0, 8.0);
}

TEST(RouteDecoder, AUTurnIsDrivenBothWays) {
  const RoadNetwork net(urbantoll::test::straight_road(4, 100.0));
  auto fixes = drive(net, {{20, 0}, {260, 0}}, 10.0, 1.0);
  const auto back = drive(net, {{260, 0}, {60, 0}}, 10.0, 1.0, 1.6, fixes.back().time_ns + 3 * kSecond_ns, 9);
  fixes.insert(fixes.end(), back.begin(), back.end());
  const Decoded d = decode(net, fixes);
  EXPECT_TRUE(d.gaps.empty());
  EXPECT_NEAR(d.length(), 240.0 + 200.0, 8.0);
}

TEST(RouteDecoder, StaysOnTheMainRoadWithAServiceRoadFiveMetresBeside) {
  // Main road east along north = 0 (3 x 100 m); a service road at north = +5 m beside it, joined
  // to it by short links at both ends. The vehicle drives east on the main road, right of its
  // centre line (south): its fixes are 1.6 m south, with 1.5 m of noise.
  CityMap m;
  m.origin = {51.5 * urbantoll::test::kDegRad, -0.1 * urbantoll::test::kDegRad, 45.0};
  for (int i = 0; i <= 3; ++i) m.nodes.push_back({0, {100.0 * i, 0.0}});
  for (int i = 0; i <= 3; ++i) m.nodes.push_back({0, {100.0 * i, 5.0}});
  for (std::uint32_t i = 0; i < 3; ++i) {
    m.segments.push_back(urbantoll::test::road(m, "main:" + std::to_string(i), i, i + 1));
    m.segments.push_back(urbantoll::test::road(m, "svc:" + std::to_string(i), 4 + i, 5 + i));
  }
  m.segments.push_back(urbantoll::test::road(m, "link:0", 0, 4));
  m.segments.push_back(urbantoll::test::road(m, "link:1", 3, 7));
  urbantoll::map::build_segments_at_node(m);
  const RoadNetwork net(std::move(m));
  const auto fixes = drive(net, {{10, 0}, {290, 0}}, 10.0, 1.5);
  const Decoded d = decode(net, fixes);
  EXPECT_NEAR(d.on(net, "main:"), 280.0, 6.0);
  EXPECT_LT(d.on(net, "svc:") + d.on(net, "link:"), 1.0);
}

TEST(RouteDecoder, NeverDrivesAOneWayStreetTheWrongWay) {
  // A 3 x 3 grid, 100 m blocks; the middle row h:1:* is one-way east. The vehicle crawls east
  // along it at 3 m/s with 2 m of noise: many fixes fall behind the previous one, which is noise,
  // not a loop round the block nor a wrong-way piece.
  const RoadNetwork net(urbantoll::test::grid_map(3, 100.0, {"h:1:0", "h:1:1"}));
  const auto fixes = drive(net, {{5, 100}, {195, 100}}, 3.0, 2.0);
  const Decoded d = decode(net, fixes);
  for (const auto& p : d.pieces) {
    const std::string& id = net.segment(p.piece.key).id;
    EXPECT_EQ(id.rfind("h:1:", 0), 0u) << id;
    EXPECT_GE(p.piece.to_along_m, p.piece.from_along_m) << id;
  }
  EXPECT_NEAR(d.length(), 190.0, 6.0);
}

TEST(RouteDecoder, ARoundaboutDrivenRound) {
  const RoadNetwork net(urbantoll::test::one_way_ring(40.0));
  // From (5, 0) one and three quarters round the 160 m ring, counter-clockwise as its one-way
  // segments go: 35 + 6 x 40 = 275 m.
  const std::vector<Eigen::Vector2d> route{{5, 0}, {40, 0}, {40, 40}, {0, 40},
                                           {0, 0}, {40, 0}, {40, 40}, {0, 40}};
  const auto fixes = drive(net, route, 8.0, 1.0, 0.0);
  const Decoded d = decode(net, fixes);
  EXPECT_TRUE(d.gaps.empty());
  EXPECT_NEAR(d.length(), 275.0, 6.0);
}

TEST(RouteDecoder, AThirtySecondGapIsBridgedAlongTheRoad) {
  const RoadNetwork net(urbantoll::test::grid_map(4, 100.0));
  // East along north = 0 to the corner at (300, 0), then north to (300, 280); no fix for 30 s
  // around the corner (a tunnel).
  auto fixes = drive(net, {{10, 0}, {300, 0}, {300, 280}}, 10.0, 1.0);
  std::vector<ChargeFix> kept;
  for (const auto& f : fixes) {
    const double t = static_cast<double>(f.time_ns - kT0) * 1e-9;
    if (t < 15.0 || t > 45.0) kept.push_back(f);
  }
  const Decoded d = decode(net, kept);
  EXPECT_TRUE(d.gaps.empty());
  EXPECT_NEAR(d.length(), 290.0 + 280.0, 8.0);
  EXPECT_NEAR(d.length(Evidence::Bridged), 310.0, 15.0) << "the 31 s without fixes, about 310 m";
}

TEST(RouteDecoder, AGapLongerThanTheBridgeBreaksThePath) {
  const RoadNetwork net(urbantoll::test::straight_road(10, 100.0));
  auto fixes = drive(net, {{10, 0}, {110, 0}}, 10.0, 0.5);
  auto later = drive(net, {{700, 0}, {800, 0}}, 10.0, 0.5, 1.6, fixes.back().time_ns + 90 * kSecond_ns, 3);
  fixes.insert(fixes.end(), later.begin(), later.end());
  const Decoded d = decode(net, fixes);
  ASSERT_EQ(d.gaps.size(), 1u);
  EXPECT_EQ(d.gaps[0].reason, "too_long");
  EXPECT_NEAR(d.length(), 200.0, 5.0);
}

TEST(RouteDecoder, AVehicleThatParksAndLeavesIsChargedWhatItDrove) {
  const RoadNetwork net(urbantoll::test::straight_road(5, 100.0));
  auto fixes = drive(net, {{10, 0}, {200, 0}}, 10.0, 1.0);
  // Parked 3 minutes at east 200: the filter says 0.05 m/s, the fixes wander by 2 m.
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 2.0);
  std::int64_t t = fixes.back().time_ns;
  for (int i = 1; i <= 180; ++i)
    fixes.push_back(fix_at(net, {200.0 + noise(rng), -1.6 + noise(rng)}, t + i * kSecond_ns, {0.05, 0.0}));
  const auto leave = drive(net, {{200, 0}, {450, 0}}, 10.0, 1.0, 1.6, t + 181 * kSecond_ns, 11);
  fixes.insert(fixes.end(), leave.begin(), leave.end());
  const Decoded d = decode(net, fixes);
  EXPECT_NEAR(d.length(), 440.0, 10.0);
}

TEST(RouteDecoder, ALoopNoFilterSpeedExplainsIsAGapNotABridge) {
  // A one-way ring of 4 x 50 m. A vehicle creeps at (30, 0) (filter speed 1 m/s); after 20 s
  // without fixes its next fixes lie 20 m behind, at (10, 0): the only forward route is 180 m
  // round the ring, where the filter says 20 m were driven. Not a route it drove: the chain breaks
  // (nothing charged across), instead of 180 m bridged.
  const RoadNetwork net(urbantoll::test::one_way_ring(50.0));
  std::vector<ChargeFix> fixes;
  for (int i = 0; i < 5; ++i) fixes.push_back(fix_at(net, {30.0, 0.0}, kT0 + i * kSecond_ns, {1.0, 0.0}));
  for (int i = 25; i < 30; ++i) fixes.push_back(fix_at(net, {10.0, 0.0}, kT0 + i * kSecond_ns, {1.0, 0.0}));
  const Decoded d = decode(net, fixes);
  EXPECT_LT(d.length(), 5.0);
  ASSERT_EQ(d.gaps.size(), 1u);
  EXPECT_EQ(d.gaps[0].reason, "no_route");
}

TEST(RouteDecoder, AWindowThatNeverAgreesIsSettledByItsBestPathAcrossABreak) {
  // Two parallel one-way roads a and b 6 m apart and a third, c, 20 m away, joined nowhere. Fixes
  // midway between a and b never tell those two apart, so their paths never meet; then the fixes
  // move onto c, which only a break reaches. The window (4 epochs here) is settled by its best
  // path, across that break, while a and b stay alive.
  CityMap m;
  m.origin = {51.5 * urbantoll::test::kDegRad, -0.1 * urbantoll::test::kDegRad, 45.0};
  m.nodes = {{0, {0.0, 0.0}},    {0, {1000.0, 0.0}}, {0, {0.0, 6.0}},
             {0, {1000.0, 6.0}}, {0, {0.0, 23.0}},   {0, {1000.0, 23.0}}};
  m.segments.push_back(urbantoll::test::road(m, "a:0", 0, 1, true));
  m.segments.push_back(urbantoll::test::road(m, "b:0", 2, 3, true));
  m.segments.push_back(urbantoll::test::road(m, "c:0", 4, 5, true));
  urbantoll::map::build_segments_at_node(m);
  const RoadNetwork net(std::move(m));
  std::vector<ChargeFix> fixes;
  for (int i = 0; i < 30; ++i)
    fixes.push_back(fix_at(net, {10.0 + 10.0 * i, i < 10 ? 3.0 : 23.0}, kT0 + i * kSecond_ns, {10.0, 0.0}));
  ChargingOptions o;
  o.route.max_window = 4;
  o.route.margin_lag = 1;
  const Decoded d = decode(net, fixes, o);
  ASSERT_EQ(d.gaps.size(), 1u);
  EXPECT_EQ(d.gaps[0].reason, "no_route");
  EXPECT_NEAR(d.on(net, "c:"), 190.0, 1.0);
  EXPECT_NEAR(d.length(), 90.0 + 190.0, 1.0);
}

TEST(RouteDecoder, DirectedRouteDistances) {
  const RoadNetwork net(urbantoll::test::straight_road(3, 100.0));
  const auto key = [&](const char* id) { return *net.key_of(id); };
  bool u = false;
  // Forward along one segment, into the next, and along-track noise backwards.
  EXPECT_NEAR(directed_route_m(net, {key("line:0"), 20, 1}, {key("line:0"), 70, 1}, 1e3, 8.0, &u), 50.0,
              1e-9);
  EXPECT_NEAR(directed_route_m(net, {key("line:0"), 20, 1}, {key("line:1"), 30, 1}, 1e3, 8.0, &u), 110.0,
              1e-6);
  EXPECT_EQ(directed_route_m(net, {key("line:0"), 20, 1}, {key("line:0"), 15, 1}, 1e3, 8.0, &u), 0.0);
  EXPECT_FALSE(u);
  // Westward: from line:1 at 30 into line:0 at 80.
  EXPECT_NEAR(directed_route_m(net, {key("line:1"), 30, -1}, {key("line:0"), 80, -1}, 1e3, 8.0, &u), 50.0,
              1e-6);
  // A U-turn on one segment, flagged for its cost.
  EXPECT_NEAR(directed_route_m(net, {key("line:1"), 60, 1}, {key("line:1"), 40, -1}, 1e3, 8.0, &u), 20.0,
              1e-9);
  EXPECT_TRUE(u);
  // Beyond the bound: unreachable.
  EXPECT_FALSE(
      std::isfinite(directed_route_m(net, {key("line:0"), 0, 1}, {key("line:2"), 90, 1}, 100.0, 8.0, &u)));
}

TEST(RouteDecoder, OptionsAreValidated) {
  RouteDecoderOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why)) << why;
  o.sigma_m = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("sigma_m"), std::string::npos);
  o = {};
  o.max_candidates = 9;
  EXPECT_FALSE(o.IsValid(&why));
  o = {};
  o.max_window = 1;
  EXPECT_FALSE(o.IsValid(&why));
  ChargingOptions c;
  c.route.beta_m = -1.0;
  EXPECT_FALSE(c.IsValid(&why));
  EXPECT_NE(why.find("beta_m"), std::string::npos);
}

}  // namespace
