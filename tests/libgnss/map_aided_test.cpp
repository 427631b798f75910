// Map-aided positioning (Fouque & Bonnifait): unknown elimination and plane fusion against exact
// ranges and against the unconstrained WLS as oracles, residual-based selection, the segment
// decoder over a turn and a one-way street, and the pipeline's availability with 3 satellites.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <random>
#include <vector>

#include "gnss/map_aided/plane_fusion.hpp"
#include "gnss/map_aided/road_selection.hpp"
#include "gnss/map_aided/segment_decoder.hpp"
#include "gnss/map_aided/unknown_elimination.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "gnss/solver/wls.hpp"
#include "test_support.hpp"

namespace urbantoll::gnss {
namespace {

using test::hong_kong;

Eigen::Vector3d ecef_of(const Eigen::Vector3d& enu) {
  const test::Frame& f = hong_kong();
  return f.rx + enu.x() * f.e + enu.y() * f.n + enu.z() * f.u;
}

/// A road network of straight segments in hong_kong()'s ENU frame, answering by brute force.
class TestRoads : public RoadCandidates {
 public:
  struct Seg {
    Eigen::Vector2d a, b;
    bool oneway = false;
    double half_width_m = 3.5;
  };
  std::vector<Seg> segs;
  double surface_up_m = 0.0;

  int candidates_near(const Eigen::Vector3d& ecef_m, double radius_m,
                      std::span<RoadCandidate> out) const override {
    const Eigen::Vector2d p = en(ecef_m);
    std::vector<std::pair<double, std::uint32_t>> near;
    for (std::uint32_t k = 0; k < segs.size(); ++k) {
      const double d = distance(segs[k], p);
      if (d <= radius_m) near.emplace_back(d, k);
    }
    std::sort(near.begin(), near.end());
    int n = 0;
    for (const auto& [d, k] : near) {
      if (n == static_cast<int>(out.size())) break;
      RoadCandidate& c = out[n++];
      c.key = k;
      c.start_m = ecef_of({segs[k].a.x(), segs[k].a.y(), surface_up_m});
      c.end_m = ecef_of({segs[k].b.x(), segs[k].b.y(), surface_up_m});
      c.length_m = (segs[k].b - segs[k].a).norm();
      c.half_width_m = segs[k].half_width_m;
      c.oneway = segs[k].oneway;
      c.distance_m = d;
    }
    return n;
  }

  /// Dijkstra over segment ends (ends within 1 cm are one node), exhaustive.
  double route_distance_m(const RoadPosition& from, const RoadPosition& to, double max_m) const override {
    const Seg& s = segs[from.key];
    const double len = (s.b - s.a).norm();
    double best = kUnreachable_m;
    if (from.key == to.key) {
      if (to.along_m >= from.along_m)
        best = to.along_m - from.along_m;
      else if (!s.oneway)
        best = from.along_m - to.along_m;
    }
    // Leave through b (forward), or through a (backward, two-way only).
    std::vector<std::pair<Eigen::Vector2d, double>> starts = {{s.b, len - from.along_m}};
    if (!s.oneway) starts.push_back({s.a, from.along_m});
    for (const auto& [node, d0] : starts) {
      const double d = d0 + node_distance(node, to);
      best = std::min(best, d);
    }
    return best <= max_m ? best : kUnreachable_m;
  }

 private:
  static Eigen::Vector2d en(const Eigen::Vector3d& ecef) {
    const test::Frame& f = hong_kong();
    const Eigen::Vector3d d = ecef - f.rx;
    return {d.dot(f.e), d.dot(f.n)};
  }
  static double distance(const Seg& s, const Eigen::Vector2d& p) {
    const Eigen::Vector2d ab = s.b - s.a;
    const double t = std::clamp((p - s.a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (s.a + t * ab - p).norm();
  }
  /// Shortest path from a node to the position `to`, entering its segment at either end allowed.
  double node_distance(const Eigen::Vector2d& start, const RoadPosition& to) const {
    std::vector<Eigen::Vector2d> nodes;
    auto id = [&](const Eigen::Vector2d& p) {
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if ((nodes[i] - p).norm() < 0.01) return static_cast<int>(i);
      nodes.push_back(p);
      return static_cast<int>(nodes.size() - 1);
    };
    const int src = id(start);
    for (const Seg& s : segs) id(s.a), id(s.b);
    std::vector<double> dist(nodes.size(), kUnreachable_m);
    dist[src] = 0.0;
    std::vector<bool> done(nodes.size(), false);
    for (std::size_t it = 0; it < nodes.size(); ++it) {
      int u = -1;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (!done[i] && (u < 0 || dist[i] < dist[u])) u = static_cast<int>(i);
      if (u < 0 || !std::isfinite(dist[u])) break;
      done[u] = true;
      for (const Seg& s : segs) {
        const int a = id(s.a), b = id(s.b);
        const double len = (s.b - s.a).norm();
        if (a == u) dist[b] = std::min(dist[b], dist[u] + len);
        if (b == u && !s.oneway) dist[a] = std::min(dist[a], dist[u] + len);
      }
    }
    const Seg& t = segs[to.key];
    const double len = (t.b - t.a).norm();
    double best = dist[id(t.a)] + to.along_m;
    if (!t.oneway) best = std::min(best, dist[id(t.b)] + len - to.along_m);
    return best;
  }
};

constexpr double kClock_m = 1234.5;

const test::Sky& sky() {
  static const test::Sky s = {{GnssSystem::Gps, 1, 5, 75},   {GnssSystem::Gps, 2, 40, 50},
                              {GnssSystem::Gps, 3, 85, 35},  {GnssSystem::Gps, 4, 120, 60},
                              {GnssSystem::Gps, 5, 160, 28}, {GnssSystem::Gps, 6, 185, 45},
                              {GnssSystem::Gps, 7, 215, 65}, {GnssSystem::Gps, 8, 250, 30},
                              {GnssSystem::Gps, 9, 280, 52}, {GnssSystem::Gps, 10, 310, 20}};
  return s;
}

/// Ranges from the ENU point `truth` to the satellites of `sats`, each plus its `noise_m`.
MeasurementSet ranges_from(const test::Sky& sats, const Eigen::Vector3d& truth,
                           const std::vector<double>& noise_m) {
  MeasurementSet ms;
  const Eigen::Vector3d p = ecef_of(truth);
  for (std::size_t i = 0; i < sats.size(); ++i) {
    const test::SatSpec& s = sats[i];
    Measurement m;
    m.sat = SatId{s.sys, static_cast<std::uint8_t>(s.prn)};
    m.sat_position_m = test::satellite_at(hong_kong(), s.az_deg, s.el_deg);
    m.range_m = (m.sat_position_m - p).norm() + kClock_m + noise_m[i];
    m.carrier_freq_hz = kFreqL1_hz;
    m.cn0_dbhz = 45.0;
    m.sat_in_reception_frame = true;
    m.atmosphere_corrected = true;
    ms.push_back(m);
  }
  return ms;
}

/// Ranges to the first `n` satellites of sky(), plus Gaussian noise of `sigma_m`.
MeasurementSet ranges(const Eigen::Vector3d& truth, int n, double sigma_m = 0.0, unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<double> noise_m(static_cast<std::size_t>(n));
  for (double& e : noise_m) e = sigma_m * noise(rng);
  return ranges_from(test::Sky(sky().begin(), sky().begin() + n), truth, noise_m);
}

WlsOptions plain_wls() {
  WlsOptions o = test::plain_wls_options();
  o.elevation_mask_rad = 0.0;
  return o;
}

struct RoadCase {
  LocalTangentFrame frame = LocalTangentFrame::at(hong_kong().rx);
  RoadObservations obs;
  RoadPlane plane;
  RoadCase(const MeasurementSet& ms, const RoadCandidate& c) {
    build_road_observations(ms, plain_wls(), 100000.0, 180.0, hong_kong().rx, frame, obs);
    plane = make_road_plane(c, frame);
  }
};

RoadCandidate road(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double up = 0.0) {
  RoadCandidate c;
  c.start_m = ecef_of({a.x(), a.y(), up});
  c.end_m = ecef_of({b.x(), b.y(), up});
  c.length_m = (b - a).norm();
  c.half_width_m = 3.5;
  return c;
}

TEST(MapAided, UnknownEliminationIsExactWithThreeSatellites) {
  // A road at azimuth 30 deg; the vehicle 42 m along it, 1.75 m right, antenna 1.5 m up.
  const Eigen::Vector2d dir(std::sin(30 * kDegToRad), std::cos(30 * kDegToRad));
  const Eigen::Vector2d right(dir.y(), -dir.x());
  const Eigen::Vector2d a(-20, -10);
  const Eigen::Vector2d p = a + 42.0 * dir + 1.75 * right;
  const RoadCase s(ranges({p.x(), p.y(), 1.5}, 3), road(a, a + 100.0 * dir));
  const RoadSolution sol = solve_unknown_elimination(s.obs, s.plane, s.frame, 1.75, {0, 0, 0});
  ASSERT_TRUE(sol.valid);
  EXPECT_EQ(sol.unknowns, 3);
  EXPECT_EQ(sol.dof, 0);
  EXPECT_NEAR(sol.on_road.along_m, 42.0, 1e-6);
  EXPECT_NEAR(sol.on_road.lateral_m, 1.75, 1e-6);
  EXPECT_NEAR(sol.on_road.up_m, 1.5, 1e-6);
  EXPECT_NEAR(sol.clock_m[0], kClock_m, 1e-6);
  EXPECT_NEAR((sol.position_m - ecef_of({p.x(), p.y(), 1.5})).norm(), 0.0, 1e-6);
}

TEST(MapAided, TwoSatellitesCannotBeSolved) {
  const RoadCase s(ranges({0, 5, 1.5}, 2), road({0, 0}, {0, 100}));
  EXPECT_FALSE(solve_unknown_elimination(s.obs, s.plane, s.frame, 0.0, {0, 0, 0}).valid);
  EXPECT_FALSE(solve_plane_fusion(s.obs, s.plane, s.frame, 0.0, 1.0, {0, 0, 0}).valid);
}

TEST(MapAided, PlaneFusionBracketsEliminationAndFreeLeastSquares) {
  // Noisy ranges, vehicle 2 m off the centre line. A very tight plane row is the elimination; a
  // very loose one is the unconstrained WLS (the repo's RTKLIB-checked solver as the oracle).
  const MeasurementSet ms = ranges({3.0, 60.0, 1.2}, 8, 3.0, 7);
  const RoadCase s(ms, road({1.0, 0.0}, {1.0, 150.0}));
  const RoadSolution elim = solve_unknown_elimination(s.obs, s.plane, s.frame, 0.0, {0, 0, 0});
  const RoadSolution tight = solve_plane_fusion(s.obs, s.plane, s.frame, 0.0, 1e-5, {0, 0, 0});
  const RoadSolution loose = solve_plane_fusion(s.obs, s.plane, s.frame, 0.0, 1e6, {0, 0, 0});
  ASSERT_TRUE(elim.valid && tight.valid && loose.valid);
  EXPECT_EQ(elim.dof, 8 - 3);
  EXPECT_EQ(tight.dof, 8 + 1 - 4);
  EXPECT_LT((tight.position_m - elim.position_m).norm(), 1e-3);
  const WlsSolution wls = solve_wls(ms, plain_wls(), 100000.0, 180.0, hong_kong().rx);
  ASSERT_TRUE(wls.valid);
  EXPECT_LT((loose.position_m - wls.position_m).norm(), 1e-3);
  EXPECT_NEAR(loose.weighted_sse, wls.weighted_sse, 1e-6);
  // The constraint costs residual: tight >= loose.
  EXPECT_GT(tight.weighted_sse, loose.weighted_sse);
}

TEST(MapAided, APredictionSteadiesThreeSatellitesAlongOneAxis) {
  // Three satellites in the road's own vertical plane, all north (a north-south street's sky):
  // the along-road coordinate and the height trade against the clock, and 2 m of noise moves the
  // snapshot solution by tens of metres. A prediction 1 m off steadies it; it is no measurement
  // (the degrees of freedom and the residual sum are the pseudoranges' own).
  const test::Sky along_road = {
      {GnssSystem::Gps, 1, 0, 30}, {GnssSystem::Gps, 2, 0, 45}, {GnssSystem::Gps, 3, 0, 60}};
  const Eigen::Vector3d truth(1.75, 60.0, 1.5);
  const MeasurementSet ms = ranges_from(along_road, truth, {2.0, -2.0, 1.5});
  const RoadCase s(ms, road({0, 0}, {0, 150}));
  const RoadSolution free = solve_unknown_elimination(s.obs, s.plane, s.frame, 1.75, {0, 0, 0});
  const RoadPrior prior{s.frame.enu(ecef_of(truth + Eigen::Vector3d(0.0, 1.0, -1.0))), 1.5, 4.0};
  const RoadSolution steadied = solve_unknown_elimination(s.obs, s.plane, s.frame, 1.75, {0, 0, 0}, prior);
  ASSERT_TRUE(free.valid && steadied.valid);
  const double free_err = (free.position_m - ecef_of(truth)).norm();
  const double steadied_err = (steadied.position_m - ecef_of(truth)).norm();
  EXPECT_GT(free_err, 10.0);
  EXPECT_LT(steadied_err, 3.0);
  EXPECT_EQ(steadied.dof, free.dof);
  EXPECT_EQ(steadied.rows, 3);
}

CandidateSolution candidate(const RoadCase& s, double lateral = 0.0) {
  CandidateSolution c;
  c.plane = s.plane;
  c.solution = solve_unknown_elimination(s.obs, s.plane, s.frame, lateral, {0, 0, 0});
  check_candidate(RoadValidityOptions{}, 1.5, 15.0, c);
  return c;
}

TEST(MapAided, ResidualSelectsTheTrueRoadOfTwoParallelOnes) {
  // Two parallel streets 12 m apart; the vehicle on the east one. The wrong street's constraint
  // leaves metres of residual the right one does not.
  const MeasurementSet ms = ranges({12.0, 40.0, 1.5}, 8, 0.3, 3);
  CandidateSolutions cs;
  cs.push_back(candidate(RoadCase(ms, road({0, 0}, {0, 100}))));
  cs.push_back(candidate(RoadCase(ms, road({12, 0}, {12, 100}))));
  ASSERT_TRUE(cs[0].valid && cs[1].valid);
  double margin = 0.0;
  EXPECT_EQ(select_by_residual(cs, &margin), 1);
  EXPECT_GT(cs[0].residual_norm, 3.0 * cs[1].residual_norm);
  EXPECT_GT(margin, 0.0);
}

TEST(MapAided, ValidityRejectsASegmentEndingBeforeTheFixAndABridgeAbove) {
  const MeasurementSet ms = ranges({0.0, 80.0, 1.5}, 8);
  // Ends 30 m before the vehicle: the constrained fix projects past its end.
  const CandidateSolution short_road = candidate(RoadCase(ms, road({0, 0}, {0, 50})));
  EXPECT_TRUE(short_road.solution.valid);
  EXPECT_FALSE(short_road.inside);
  EXPECT_FALSE(short_road.valid);
  // A bridge 25 m above the vehicle's road.
  const CandidateSolution bridge = candidate(RoadCase(ms, road({0, 0}, {0, 150}, 25.0)));
  EXPECT_TRUE(bridge.inside);
  EXPECT_FALSE(bridge.height_ok);
  EXPECT_NEAR(bridge.height_error_m, -25.0, 1e-3);
  const CandidateSolution right = candidate(RoadCase(ms, road({0, 0}, {0, 150})));
  EXPECT_TRUE(right.valid);
}

TEST(MapAided, ConnectedSegmentPreferredOverASmallerResidual) {
  CandidateSolutions cs;
  cs.resize(2);
  cs[0].valid = cs[1].valid = true;
  cs[0].residual_norm = 2.0;
  cs[1].residual_norm = 1.0;
  cs[0].connected = true;
  EXPECT_EQ(select_by_residual(cs, nullptr), 0);
  cs[0].connected = false;
  EXPECT_EQ(select_by_residual(cs, nullptr), 1);
}

/// The pipeline over a drive: north on segment 0 (x = 0), right turn east onto segment 1 at
/// (0, 100), beside a parallel one-way street 8 m east of segment 0 running south (segment 2).
TestRoads turn_roads() {
  TestRoads r;
  r.segs.push_back({{0, 0}, {0, 100}, false, 3.5});
  r.segs.push_back({{0, 100}, {200, 100}, false, 3.5});
  r.segs.push_back({{8, 95}, {8, 0}, true, 3.5});
  return r;
}

/// Truth along the drive at 10 m/s: (segment, ENU position), driving on the right half.
std::pair<std::uint32_t, Eigen::Vector3d> drive(double t_s) {
  const double s = 10.0 * t_s;
  if (s < 100.0) return {0u, {1.75, s, 1.5}};
  return {1u, {s - 100.0, 100.0 - 1.75, 1.5}};
}

PipelineOptions map_options(SolveMode mode) {
  PipelineOptions o;
  o.mode = mode;
  o.wls = plain_wls();
  o.cn0_reference.adaptive = false;
  return o;
}

TEST(MapAidedPipeline, FollowsTheTurnAndNeverTakesTheOneWayStreetAgainstItsDirection) {
  const TestRoads roads = turn_roads();
  for (const RoadSelectionRule rule : {RoadSelectionRule::Decoder, RoadSelectionRule::Residual}) {
    PipelineOptions o = map_options(SolveMode::Spp);
    o.map_aided.selection = rule;
    PositioningPipeline pipe(o);
    SolveContext ctx;
    ctx.roads = &roads;
    int right = 0, epochs = 0;
    for (int k = 0; k < 25; ++k) {
      const auto [key, truth] = drive(k);
      const Fix f = pipe.solve_measurements(ranges(truth, 8, 1.0, 100 + k),
                                            GpsTime::from_week_tow(2050, 100000.0 + k), 180.0, ctx);
      ASSERT_TRUE(f.has_position()) << k;
      ASSERT_EQ(f.road.state, RoadState::Matched) << k;
      ++epochs;
      right += f.road.key == key;
      EXPECT_NE(f.road.key, 2u) << "epoch " << k << ": a one-way street driven against its direction";
      const Eigen::Vector3d d = ecef_to_enu(f.position_m, ecef_of(truth));
      EXPECT_LT(std::hypot(d.x(), d.y()), 5.0) << k;
    }
    // The epoch at the junction itself may go either way.
    EXPECT_GE(right, epochs - 1) << to_string(rule);
  }
}

TEST(MapAidedPipeline, ThreeSatellitesStillGiveFixesOnTheRoad) {
  const TestRoads roads = turn_roads();
  PipelineOptions o = map_options(SolveMode::Spp);
  PositioningPipeline with_map(o), without(o);
  SolveContext ctx, none;
  ctx.roads = &roads;
  int fixes_map = 0, fixes_plain = 0;
  for (int k = 0; k < 8; ++k) {
    const auto [key, truth] = drive(k);
    // Epoch 0 has 8 satellites (the prior); then 3 only.
    const MeasurementSet ms = ranges(truth, k == 0 ? 8 : 3, 0.5, 200 + k);
    const GpsTime t = GpsTime::from_week_tow(2050, 100000.0 + k);
    const Fix a = with_map.solve_measurements(ms, t, 180.0, ctx);
    const Fix b = without.solve_measurements(ms, t, 180.0, none);
    if (k == 0) continue;
    fixes_plain += b.has_position();
    if (!a.has_position()) continue;
    ++fixes_map;
    EXPECT_EQ(a.road.key, key);
    EXPECT_EQ(a.status, FixStatus::Unchecked);  // no redundancy
    const Eigen::Vector3d d = ecef_to_enu(a.position_m, ecef_of(truth));
    EXPECT_LT(std::hypot(d.x(), d.y()), 5.0) << k;
  }
  EXPECT_EQ(fixes_plain, 0);
  EXPECT_EQ(fixes_map, 7);
}

TEST(MapAidedPipeline, TrackModeKeepsTheFilterOnTheRoad) {
  const TestRoads roads = turn_roads();
  PositioningPipeline pipe(map_options(SolveMode::Track));
  SolveContext ctx;
  ctx.roads = &roads;
  std::vector<double> lateral;
  for (int k = 0; k < 9; ++k) {
    const auto [key, truth] = drive(k);
    const Fix f = pipe.solve_measurements(ranges(truth, 8, 2.0, 300 + k),
                                          GpsTime::from_week_tow(2050, 100000.0 + k), 180.0, ctx);
    ASSERT_EQ(f.road.state, RoadState::Matched);
    EXPECT_EQ(f.road.key, key);
    lateral.push_back(std::fabs(f.road.lateral_m - 1.75));
  }
  std::sort(lateral.begin(), lateral.end());
  EXPECT_LT(lateral[lateral.size() / 2], 1.5);
}

/// A hand-made candidate at `along_m` on segment `key` of `roads` (solution and tests set directly).
CandidateSolution at(const TestRoads& roads, std::uint32_t key, double along_m, double sse) {
  std::array<RoadCandidate, 8> found{};
  const TestRoads::Seg& seg = roads.segs[key];
  const Eigen::Vector2d dir = (seg.b - seg.a).normalized();
  const Eigen::Vector2d p = seg.a + along_m * dir;
  const int n = roads.candidates_near(ecef_of({p.x(), p.y(), 0.0}), 200.0, found);
  CandidateSolution c;
  for (int k = 0; k < n; ++k)
    if (found[k].key == key) c.plane = make_road_plane(found[k], LocalTangentFrame::at(hong_kong().rx));
  c.solution.valid = true;
  c.solution.on_road.along_m = along_m;
  c.solution.position_m = ecef_of({p.x(), p.y(), 1.5});
  c.solution.weighted_sse = sse;
  c.valid = true;
  return c;
}

TEST(SegmentDecoder, TheLagRevisesAJunctionDecisionWithTheRoadTakenAfterIt) {
  // North on A (0 then 2); B leaves the junction at (0, 50) eastwards, one way. At the junction
  // epoch B fits slightly better; the next epochs are on A beyond it, unreachable from B.
  TestRoads roads;
  roads.segs.push_back({{0, 0}, {0, 50}, false, 3.5});
  roads.segs.push_back({{0, 50}, {60, 50}, true, 3.5});
  roads.segs.push_back({{0, 50}, {0, 100}, false, 3.5});
  SegmentDecoderOptions o;
  o.lag_epochs = 2;
  SegmentDecoder d(o);
  auto epoch = [&](double t, std::initializer_list<CandidateSolution> cs) {
    CandidateSolutions c;
    for (const CandidateSolution& x : cs) c.push_back(x);
    return c[d.step(t, c, roads, nullptr)].plane.candidate.key;
  };
  EXPECT_EQ(epoch(0, {at(roads, 0, 40, 1.0)}), 0u);
  EXPECT_EQ(epoch(1, {at(roads, 0, 49.5, 3.0), at(roads, 1, 0.5, 0.5)}), 1u);  // lag 0: B
  EXPECT_EQ(epoch(2, {at(roads, 2, 10, 1.0)}), 2u);
  EXPECT_EQ(epoch(3, {at(roads, 2, 20, 1.0)}), 2u);
  const SegmentDecision late = d.decided(2);  // the junction epoch, revised
  ASSERT_TRUE(late.valid);
  EXPECT_DOUBLE_EQ(late.time_s, 1.0);
  EXPECT_EQ(late.hypothesis.key, 0u);
  EXPECT_FALSE(d.decided(3).valid);  // beyond the configured lag
}

TEST(SegmentDecoder, AStoppedVehicleJitteringBackwardsStaysOnItsOneWaySegment) {
  TestRoads roads;
  roads.segs.push_back({{0, 0}, {0, 100}, true, 3.5});
  roads.segs.push_back({{0, 100}, {0, 200}, true, 3.5});
  SegmentDecoder d(SegmentDecoderOptions{});
  const double along[] = {98.0, 98.6, 97.9, 98.3, 97.5};
  for (int k = 0; k < 5; ++k) {
    CandidateSolutions c;
    c.push_back(at(roads, 0, along[k], 1.0));
    c.push_back(at(roads, 1, 0.0, 1.0));
    c.back().outside_m = 100.0 - along[k];
    c.back().solution.on_road.along_m = along[k] - 100.0;
    EXPECT_EQ(d.step(k, c, roads, nullptr), 0) << k;
  }
}

TEST(MapAidedPipeline, TrackOnThreeSatellitesKeepsItsFilterOnTheRoad) {
  const TestRoads roads = turn_roads();
  PositioningPipeline pipe(map_options(SolveMode::Track));
  SolveContext ctx;
  ctx.roads = &roads;
  int three = 0;
  for (int k = 0; k < 9; ++k) {
    const auto [key, truth] = drive(k);
    const MeasurementSet ms = ranges(truth, k < 5 ? 8 : 3, 0.5, 400 + k);
    const Fix f = pipe.solve_measurements(ms, GpsTime::from_week_tow(2050, 100000.0 + k), 180.0, ctx);
    ASSERT_TRUE(f.has_position()) << k;
    if (k < 5) continue;
    ++three;
    EXPECT_EQ(f.road.key, key) << k;
    EXPECT_FALSE(f.road.road_solution) << k;  // the filter's position, not a snapshot
    EXPECT_GT(f.velocity_mps.norm(), 5.0) << k;
    const Eigen::Vector3d d = ecef_to_enu(f.position_m, ecef_of(truth));
    EXPECT_LT(std::hypot(d.x(), d.y()), 3.0) << k;
  }
  EXPECT_EQ(three, 4);
}

TEST(MapAided, OptionsValidate) {
  MapAidedOptions o;
  EXPECT_EQ(o.validate(), "");
  o.max_candidates = 0;
  EXPECT_NE(o.validate(), "");
  o = MapAidedOptions{};
  o.decoder.transition_beta_m = 0.0;
  EXPECT_NE(o.validate(), "");
  EXPECT_THROW(road_method_from_string("plane"), std::invalid_argument);
  EXPECT_EQ(road_selection_from_string("residual"), RoadSelectionRule::Residual);
}

}  // namespace
}  // namespace urbantoll::gnss
