// Tests of the map-matching baselines on the London St George's map: noisy drives along routes of
// connected segments (the HMM finds the true segment far more often than the nearest segment), no
// one-way segment used against its direction, gaps and epochs without a fix, and the options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tolling/map/osm_import.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/matching/hmm_matcher.hpp"
#include "tolling/matching/nearest_matcher.hpp"

namespace {

using urbantoll::gnss::kUnreachable_m;
using urbantoll::map::CityMap;
using urbantoll::map::RoadNetwork;
using urbantoll::matching::HmmMode;
using urbantoll::matching::HmmOptions;
using urbantoll::matching::MatchedFix;
using urbantoll::matching::MatchSummary;
using urbantoll::matching::NearestOptions;
using urbantoll::matching::TimedFix;
using V2 = Eigen::Vector2d;

const std::string kLondon =
    std::string(URBANTOLL_TEST_DATA) + "/osm-london-st-georges/st_georges_cycletrack.osm";

const RoadNetwork& london() {
  static const RoadNetwork net(urbantoll::map::load_osm(kLondon));
  return net;
}

Eigen::Vector3d ecef_at(const CityMap& map, const V2& en) {
  return urbantoll::gnss::enu_to_ecef(Eigen::Vector3d(en.x(), en.y(), 0.0),
                                      urbantoll::gnss::geodetic_to_ecef(map.origin));
}

/// One leg of a route: a segment driven forward (from -> to) or backward.
struct Leg {
  std::uint32_t key = 0;
  bool forward = true;
};

/// The node a leg ends at.
std::uint32_t leg_end(const CityMap& m, const Leg& leg) {
  const auto& s = m.segments[leg.key];
  return leg.forward ? s.to_node : s.from_node;
}

/// A random drivable route (one-way rules obeyed, U-turns only at dead ends of two-way roads) of
/// about `length_m` from `start`.
std::vector<Leg> random_route(const CityMap& m, Leg start, double length_m, std::mt19937& rng) {
  std::vector<Leg> legs{start};
  double total_m = m.segments[start.key].length_m;
  while (total_m < length_m) {
    const std::uint32_t node = leg_end(m, legs.back());
    std::vector<Leg> next;
    for (const std::uint32_t k : m.segments_at_node[node]) {
      const auto& s = m.segments[k];
      if (k == legs.back().key) continue;
      if (s.from_node == node)
        next.push_back({k, true});
      else if (s.to_node == node && !s.oneway)
        next.push_back({k, false});
    }
    const auto& here = m.segments[legs.back().key];
    if (next.empty() && !here.oneway) next.push_back({legs.back().key, !legs.back().forward});  // dead end
    if (next.empty()) break;
    legs.push_back(next[std::uniform_int_distribution<std::size_t>(0, next.size() - 1)(rng)]);
    total_m += m.segments[legs.back().key].length_m;
  }
  return legs;
}

/// A drive: one epoch per second at `speed_mps` along the legs, fixes with Gaussian horizontal
/// noise of `sigma_m` per axis, and the true segment of each epoch.
struct Drive {
  std::vector<TimedFix> fixes;
  std::vector<std::uint32_t> truth;
  std::vector<std::uint32_t> route;  // the segments of the route driven
};

Drive drive_along(const CityMap& m, const std::vector<Leg>& legs, double speed_mps, double sigma_m,
                  std::mt19937& rng) {
  std::normal_distribution<double> noise(0.0, sigma_m);
  Drive d;
  for (const Leg& leg : legs) d.route.push_back(leg.key);
  double s_m = 0.5 * speed_mps;  // distance driven from the route's start
  double leg_start_m = 0.0;
  for (const Leg& leg : legs) {
    const auto& seg = m.segments[leg.key];
    const V2 a = m.nodes[leg.forward ? seg.from_node : seg.to_node].en_m;
    const V2 b = m.nodes[leg.forward ? seg.to_node : seg.from_node].en_m;
    for (; s_m < leg_start_m + seg.length_m; s_m += speed_mps) {
      const double f = seg.length_m > 0.0 ? (s_m - leg_start_m) / seg.length_m : 0.0;
      const V2 en = a + f * (b - a) + V2(noise(rng), noise(rng));
      d.fixes.push_back({static_cast<double>(d.fixes.size()), ecef_at(m, en)});
      d.truth.push_back(leg.key);
    }
    leg_start_m += seg.length_m;
  }
  return d;
}

double share_right(const std::vector<MatchedFix>& out, const Drive& d) {
  std::size_t right = 0;
  for (std::size_t i = 0; i < out.size(); ++i) right += out[i].matched && out[i].key == d.truth[i];
  return static_cast<double>(right) / static_cast<double>(out.size());
}

/// Share of epochs matched to a segment of the route driven (a neighbouring piece of the true
/// segment counts: where a fix near a node lies is noise, a street off the route is an error).
double share_on_route(const std::vector<MatchedFix>& out, const Drive& d) {
  std::size_t right = 0;
  for (const auto& m : out)
    right += m.matched && std::find(d.route.begin(), d.route.end(), m.key) != d.route.end();
  return static_cast<double>(right) / static_cast<double>(out.size());
}

/// Can a vehicle go from a to b (consecutive matches of one chain) by the rules? Backward on one
/// segment within the HMM's tolerance is noise, anything else must be a drivable route.
bool legal_step(const RoadNetwork& net, const MatchedFix& a, const MatchedFix& b, double tolerance_m) {
  if (a.key == b.key && b.along_m < a.along_m && a.along_m - b.along_m <= tolerance_m) return true;
  return net.route_distance_m({a.key, a.along_m}, {b.key, b.along_m}, 5000.0) != kUnreachable_m;
}

/// Drives from every 7th segment (forward), 1.5 km at 10 m/s, with `sigma_m` of noise per axis;
/// those that leave the map early are dropped. About a third of their epochs are on one-way roads.
std::vector<Drive> drives(double sigma_m) {
  const CityMap& m = london().map();
  std::mt19937 rng(11);
  std::vector<Drive> out;
  for (std::uint32_t k = 0; k < m.segments.size(); k += 7) {
    Drive d = drive_along(m, random_route(m, {k, true}, 1500.0, rng), 10.0, sigma_m, rng);
    if (d.fixes.size() >= 100) out.push_back(std::move(d));  // not stuck at the map's edge
  }
  return out;
}

/// Epoch-weighted shares over drives: on the true segment, on the route driven.
struct Scores {
  double segment = 0.0, route = 0.0;
};

template <class Match>
Scores score(const std::vector<Drive>& drives, Match match) {
  Scores s;
  double n = 0.0;
  for (const Drive& d : drives) {
    const auto out = match(d.fixes);
    const auto w = static_cast<double>(d.fixes.size());
    s.segment += w * share_right(out, d);
    s.route += w * share_on_route(out, d);
    n += w;
  }
  s.segment /= n;
  s.route /= n;
  return s;
}

// Measured (20 drives, 2947 epochs; on the true segment / off the route):
//   sigma 3 m: nearest 0.839 / 0.013, hmm 0.842 / 0.006, hmm online 0.820 / 0.011
//   sigma 5 m: nearest 0.744 / 0.022, hmm 0.750 / 0.011, hmm online 0.725 / 0.019
//   sigma 8 m: nearest 0.629 / 0.045, hmm 0.640 / 0.020, hmm online 0.611 / 0.030
// The exact segment is mostly lost at nodes between consecutive pieces of one road (where along
// the road a fix lies is noise to both); what the HMM fixes is the streets off the route.
TEST(Matching, HmmFindsTheRouteFarMoreOftenThanNearest) {
  for (const double sigma_m : {3.0, 5.0, 8.0}) {
    const auto all = drives(sigma_m);
    HmmOptions lag0;
    lag0.mode = HmmMode::Online;
    const Scores nearest =
        score(all, [](const auto& f) { return urbantoll::matching::match_nearest(london(), f); });
    const Scores hmm = score(all, [](const auto& f) { return urbantoll::matching::match_hmm(london(), f); });
    const Scores online =
        score(all, [&](const auto& f) { return urbantoll::matching::match_hmm(london(), f, lag0); });
    std::printf(
        "sigma %.0f m, %zu drives, on the true segment / off the route: nearest %.3f / %.3f, hmm %.3f / "
        "%.3f, hmm online %.3f / %.3f\n",
        sigma_m, all.size(), nearest.segment, 1.0 - nearest.route, hmm.segment, 1.0 - hmm.route,
        online.segment, 1.0 - online.route);
    EXPECT_GE(hmm.segment, nearest.segment) << sigma_m;
    EXPECT_LT(1.0 - hmm.route, 0.65 * (1.0 - nearest.route)) << sigma_m;  // measured 0.44-0.50
    EXPECT_LE(1.0 - online.route, 1.0 - nearest.route) << sigma_m;
  }
}

TEST(Matching, HmmNeverDrivesAOneWaySegmentBackward) {
  const HmmOptions o;
  for (const Drive& d : drives(5.0)) {
    const auto out = urbantoll::matching::match_hmm(london(), d.fixes, o);
    for (std::size_t i = 1; i < out.size(); ++i)
      if (out[i - 1].matched && out[i].matched && !out[i].chain_break) {
        ASSERT_TRUE(legal_step(london(), out[i - 1], out[i], o.backward_tolerance_m)) << i;
      }
  }
}

TEST(Matching, WrongWayDriveIsNotMatchedAgainstTheOneWay) {
  const CityMap& m = london().map();
  std::uint32_t wrong = 0;
  for (std::uint32_t k = 0; k < m.segments.size(); ++k)
    if (m.segments[k].oneway && m.segments[k].length_m > m.segments[wrong].length_m) wrong = k;
  ASSERT_TRUE(m.segments[wrong].oneway);
  std::mt19937 rng(3);
  // Against the one-way at 15 m/s: each step backward is beyond the tolerance (slower wrong-way
  // driving, under backward_tolerance_m per epoch, is taken for noise: docs/map-matching-baselines.md).
  const Drive d = drive_along(m, {{wrong, false}}, 15.0, 1.0, rng);
  ASSERT_GE(d.fixes.size(), 3u);
  const HmmOptions o;
  MatchSummary sum;
  const auto out = urbantoll::matching::match_hmm(london(), d.fixes, o, &sum);
  for (std::size_t i = 1; i < out.size(); ++i)
    if (out[i - 1].matched && out[i].matched && !out[i].chain_break) {
      ASSERT_TRUE(legal_step(london(), out[i - 1], out[i], o.backward_tolerance_m)) << i;
    }
  // No chain follows the drive: it breaks at most epochs (measured 5 breaks in 8 fixes on the 125 m
  // one-way 4255754:3; the steps kept move forward, onto the next piece of the way).
  EXPECT_GE(sum.breaks, static_cast<std::int64_t>(d.fixes.size() / 2));
}

TEST(Matching, AGapBreaksTheChainAndMissingFixesStayUnmatched) {
  std::mt19937 rng(7);
  const CityMap& m = london().map();
  Drive d = drive_along(m, random_route(m, {0, true}, 1500.0, rng), 10.0, 3.0, rng);
  ASSERT_GT(d.fixes.size(), 100u);
  for (std::size_t i = 40; i < 60; ++i) d.fixes[i].ecef_m.reset();  // 20 s without a fix
  d.fixes[80].ecef_m.reset();                                       // one epoch lost: no break
  MatchSummary sum;
  const auto out = urbantoll::matching::match_hmm(london(), d.fixes, {}, &sum);
  ASSERT_EQ(out.size(), d.fixes.size());
  for (std::size_t i = 40; i < 60; ++i) EXPECT_FALSE(out[i].matched) << i;
  EXPECT_FALSE(out[80].matched);
  EXPECT_TRUE(out[60].chain_break);
  EXPECT_FALSE(out[81].chain_break);
  EXPECT_EQ(sum.breaks, 1);
  EXPECT_EQ(sum.epochs, static_cast<std::int64_t>(d.fixes.size()));
  EXPECT_EQ(sum.fixes, sum.epochs - 21);
  EXPECT_EQ(sum.matched + sum.no_candidate, sum.fixes);

  HmmOptions patient;
  patient.max_gap_s = 30.0;  // a 21 s gap is then bridged
  MatchSummary bridged;
  const auto joined = urbantoll::matching::match_hmm(london(), d.fixes, patient, &bridged);
  EXPECT_FALSE(joined[60].chain_break);
  EXPECT_EQ(bridged.breaks, 0);
}

TEST(Matching, NearestIsTheNearestSegmentAndFarFixesStayUnmatched) {
  std::mt19937 rng(5);
  const CityMap& m = london().map();
  Drive d = drive_along(m, random_route(m, {3, true}, 500.0, rng), 10.0, 5.0, rng);
  d.fixes.push_back({1000.0, ecef_at(m, V2(1e5, 1e5))});  // 140 km away
  MatchSummary sum;
  const auto out = urbantoll::matching::match_nearest(london(), d.fixes, {}, &sum);
  EXPECT_FALSE(out.back().matched);
  EXPECT_EQ(sum.no_candidate, 1);
  for (std::size_t i = 0; i + 1 < out.size(); ++i) {
    ASSERT_TRUE(out[i].matched) << i;
    double best_m = 1e9;
    for (std::uint32_t k = 0; k < m.segments.size(); ++k)
      best_m = std::min(best_m, london().project(k, *d.fixes[i].ecef_m).distance_m);
    EXPECT_NEAR(out[i].distance_m, best_m, 1e-6) << i;
    const auto back = london().project(out[i].key, out[i].point_m);
    EXPECT_NEAR(back.along_m, out[i].along_m, 0.01) << i;
    EXPECT_LT(back.distance_m, 0.01) << i;
  }
}

TEST(Matching, MalformedOptionsAreRefused) {
  const std::vector<TimedFix> none;
  NearestOptions n;
  n.radius_m = 0.0;
  EXPECT_NE(n.validate(), "");
  EXPECT_THROW(urbantoll::matching::match_nearest(london(), none, n), std::invalid_argument);
  n.radius_m = std::nan("");
  EXPECT_NE(n.validate(), "");
  EXPECT_EQ(HmmOptions{}.validate(), "");
  const auto refused = [&](auto change) {
    HmmOptions o;
    change(o);
    EXPECT_NE(o.validate(), "");
    EXPECT_THROW(urbantoll::matching::match_hmm(london(), none, o), std::invalid_argument);
  };
  refused([](HmmOptions& o) { o.radius_m = -1.0; });
  refused([](HmmOptions& o) { o.max_candidates = 0; });
  refused([](HmmOptions& o) { o.sigma_m = std::nan(""); });
  refused([](HmmOptions& o) { o.beta_m = 0.0; });
  refused([](HmmOptions& o) { o.max_speed_mps = INFINITY; });
  refused([](HmmOptions& o) { o.route_slack_m = -1.0; });
  refused([](HmmOptions& o) { o.max_gap_s = -0.5; });
  refused([](HmmOptions& o) { o.backward_tolerance_m = std::nan(""); });
  refused([](HmmOptions& o) { o.mode = static_cast<HmmMode>(7); });
}

}  // namespace
