// Tests of clipping paths to zones: GEOS clip against a brute-force oracle (dense sampling with
// ray-casting point-in-polygon, transitions bisected) on random polylines over the London CCZ and
// synthetic polygons with holes; boundary cases; contains(); concurrent const use.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <thread>

#include "tolling/map/local_frame.hpp"
#include "tolling/zones/zone_set.hpp"

namespace {

using urbantoll::zones::PlanarZones;
using urbantoll::zones::Zone;
using urbantoll::zones::ZoneInterval;
using urbantoll::zones::ZoneSet;
using Path = std::vector<Eigen::Vector2d>;

constexpr double kDeg = std::numbers::pi / 180.0;
const urbantoll::gnss::Geodetic kLondon{51.5115 * kDeg, -0.1192 * kDeg, 0.0};

/// A zone's polygons in the frame: outer ring first, then holes (closed rings).
using Shape = std::vector<std::vector<Path>>;

Shape shape_in_frame(const Zone& zone, const urbantoll::map::LocalFrame& frame) {
  Shape out;
  auto en = [&](const Zone::Ring& r) {
    Path p;
    for (const auto& q : r) p.push_back(frame.to_en(q.y() * kDeg, q.x() * kDeg));
    return p;
  };
  for (const auto& poly : zone.polygons) {
    out.push_back({en(poly.outer)});
    for (const auto& h : poly.holes) out.back().push_back(en(h));
  }
  return out;
}

/// Ray casting: inside one ring (even-odd crossings of a ray towards +x).
bool in_ring(const Path& r, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0; i + 1 < r.size(); ++i) {
    const auto &a = r[i], &b = r[i + 1];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < a.x() + (p.y() - a.y()) * (b.x() - a.x()) / (b.y() - a.y())) {
      in = !in;
    }
  }
  return in;
}

/// Inside the zone: inside some polygon's outer ring and none of its holes (polygons may overlap).
bool inside(const Shape& shape, const Eigen::Vector2d& p) {
  for (const auto& poly : shape) {
    bool in = in_ring(poly[0], p);
    for (std::size_t h = 1; in && h < poly.size(); ++h) in = !in_ring(poly[h], p);
    if (in) return true;
  }
  return false;
}

struct Walk {
  const Path& path;
  std::vector<double> cum;
  explicit Walk(const Path& p) : path(p), cum(p.size(), 0.0) {
    for (std::size_t i = 1; i < p.size(); ++i) cum[i] = cum[i - 1] + (p[i] - p[i - 1]).norm();
  }
  Eigen::Vector2d at(double s) const {
    std::size_t i = 0;
    while (i + 2 < path.size() && cum[i + 1] < s) ++i;
    const double len = cum[i + 1] - cum[i];
    const double t = len > 0.0 ? std::clamp((s - cum[i]) / len, 0.0, 1.0) : 0.0;
    return path[i] + t * (path[i + 1] - path[i]);
  }
};

/// Transitions of inside() along the path: sampled every `step_m`, each bisected to 1e-8 m.
std::vector<double> oracle_transitions(const Shape& rings, const Walk& w, double step_m) {
  std::vector<double> out;
  const double total = w.cum.back();
  const int n = static_cast<int>(std::ceil(total / step_m));
  bool prev = inside(rings, w.at(0.0));
  for (int k = 1; k <= n; ++k) {
    double lo = (k - 1) * total / n, hi = k * total / n;
    const bool now = inside(rings, w.at(hi));
    if (now == prev) continue;
    while (hi - lo > 1e-8) {
      const double mid = 0.5 * (lo + hi);
      (inside(rings, w.at(mid)) == prev ? lo : hi) = mid;
    }
    out.push_back(0.5 * (lo + hi));
    prev = now;
  }
  return out;
}

/// Checks the clip of one zone against the oracle: every oracle transition is an interval end
/// within tol; every interval end is a true transition (inside just before xor just after); the
/// samples agree with interval membership.
void expect_matches_oracle(const PlanarZones& pz, const Shape& rings, std::uint32_t zone, const Path& path,
                           double tol_m) {
  std::vector<ZoneInterval> got;
  pz.clip(path, got);
  std::vector<double> ends;
  for (const auto& iv : got) {
    ASSERT_EQ(iv.zone, zone);
    ASSERT_LT(iv.from_m, iv.to_m);
    ends.push_back(iv.from_m);
    ends.push_back(iv.to_m);
  }
  const Walk w(path);
  for (double s : oracle_transitions(rings, w, 0.5)) {
    double best = 1e300;
    for (double e : ends) best = std::min(best, std::abs(e - s));
    EXPECT_LT(best, tol_m) << "oracle transition at " << s << " m missing";
  }
  const double total = w.cum.back();
  for (double e : ends) {
    if (e <= 1e-9 || e >= total - 1e-9) continue;  // path ends are no transitions
    EXPECT_NE(inside(rings, w.at(e - 1e-5)), inside(rings, w.at(e + 1e-5))) << "end at " << e << " m";
  }
  for (double s = 0.123; s < total; s += 1.0) {
    bool in_clip = false;
    for (const auto& iv : got) in_clip = in_clip || (iv.from_m <= s && s <= iv.to_m);
    EXPECT_EQ(in_clip, inside(rings, w.at(s))) << "at " << s << " m";
  }
}

Path random_path(std::mt19937_64& rng, const Eigen::Vector2d& center, double spread_m, int points) {
  std::uniform_real_distribution<double> u(-spread_m, spread_m);
  Path p;
  for (int i = 0; i < points; ++i) p.push_back(center + Eigen::Vector2d(u(rng), u(rng)));
  return p;
}

/// A zone in degrees around kLondon from east/north rings.
Zone zone_from_en(const std::string& id, const std::vector<std::pair<Path, std::vector<Path>>>& polygons) {
  const urbantoll::map::LocalFrame frame(kLondon);
  Zone z;
  z.id = id;
  for (const auto& [outer, holes] : polygons) {
    Zone::Polygon p;
    auto to_deg = [&](const Path& ring) {
      Zone::Ring out;
      for (const auto& en : ring) {
        const auto g = frame.to_geodetic(en);
        out.emplace_back(g.lon_rad / kDeg, g.lat_rad / kDeg);
      }
      out.push_back(out.front());
      return out;
    };
    p.outer = to_deg(outer);
    for (const auto& h : holes) p.holes.push_back(to_deg(h));
    z.polygons.push_back(std::move(p));
  }
  return z;
}

ZoneSet synthetic() {
  const Path square = {{0, 0}, {1000, 0}, {1000, 1000}, {0, 1000}};
  const Path hole1 = {{200, 200}, {400, 200}, {400, 400}, {200, 400}};
  const Path hole2 = {{600, 500}, {800, 700}, {600, 900}};
  const Path comb = {{1200, 0},   {1800, 0},   {1800, 600}, {1700, 600}, {1700, 100}, {1600, 100},
                     {1600, 600}, {1500, 600}, {1500, 100}, {1400, 100}, {1400, 600}, {1200, 600}};
  return ZoneSet({zone_from_en("holes", {{square, {hole1, hole2}}, {comb, {}}})});
}

TEST(ZonesClip, LondonCczMatchesBruteForceOracle) {
  const ZoneSet set = ZoneSet::load(std::string(URBANTOLL_TEST_DATA) + "/zones/london-ccz/london-ccz.json");
  const urbantoll::map::LocalFrame frame(kLondon);
  const auto pz = set.in_frame(frame);
  const Shape shape = shape_in_frame(set.zones()[0], frame);
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 6; ++trial) {
    expect_matches_oracle(*pz, shape, 0, random_path(rng, {0.0, 0.0}, 3000.0, 5), 1e-6);
  }
}

TEST(ZonesClip, LondonPiecesAroundBoundaryVerticesMatchOracle) {
  // Short pieces (as the charging sends them) around every 40th boundary vertex: each crosses or
  // grazes the boundary, through the cut-to-box overlay.
  const ZoneSet set = ZoneSet::load(std::string(URBANTOLL_TEST_DATA) + "/zones/london-ccz/london-ccz.json");
  const urbantoll::map::LocalFrame frame(kLondon);
  const auto pz = set.in_frame(frame);
  const Shape shape = shape_in_frame(set.zones()[0], frame);
  std::mt19937_64 rng(3);
  int crossing = 0;
  for (std::size_t v = 0; v < shape[0][0].size(); v += 40) {
    const Path piece = random_path(rng, shape[0][0][v], 20.0, 4);
    expect_matches_oracle(*pz, shape, 0, piece, 1e-6);
    std::vector<ZoneInterval> got;
    pz->clip(piece, got);
    const Walk w(piece);
    crossing += !got.empty() && (got.size() > 1 || got[0].from_m > 0.0 || got[0].to_m < w.cum.back());
  }
  EXPECT_GT(crossing, 10);  // the case is exercised (pieces cut by the boundary)
}

TEST(ZonesClip, SyntheticHolesMatchBruteForceOracle) {
  const ZoneSet set = synthetic();
  const urbantoll::map::LocalFrame frame(kLondon);
  const auto pz = set.in_frame(frame);
  const Shape shape = shape_in_frame(set.zones()[0], frame);
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    expect_matches_oracle(*pz, shape, 0, random_path(rng, {900.0, 500.0}, 1000.0, 2 + trial % 7), 1e-6);
  }
}

class ZonesClipBoundary : public ::testing::Test {
 protected:
  // A 1 km square zone (exact in the frame up to the projection's round trip, ~1e-9 m).
  void SetUp() override {
    pz_ = ZoneSet({zone_from_en("sq", {{{{0, 0}, {1000, 0}, {1000, 1000}, {0, 1000}}, {}}})})
              .in_frame(urbantoll::map::LocalFrame(kLondon));
  }
  std::vector<ZoneInterval> clip(const Path& p) const {
    std::vector<ZoneInterval> out;
    pz_->clip(p, out);
    return out;
  }
  std::shared_ptr<const PlanarZones> pz_;
};

/// Arc length along a -> b where it crosses the line through p and q (closed form).
double crossing_m(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& p,
                  const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = b - a, e = q - p;
  const double t = ((p - a).x() * e.y() - (p - a).y() * e.x()) / (d.x() * e.y() - d.y() * e.x());
  return t * d.norm();
}

// The square's corners in the frame are (0, 0) ... (1000, 1000) up to ~2e-5 m (the degrees went
// through the plane and back at height 0): expected values use the actual corners c[0..3].
TEST_F(ZonesClipBoundary, CrossingEntirelyInsideAndOutside) {
  const auto c = pz_->rings(0)[0];
  auto iv = clip({{-100, 500}, {1100, 500}});
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_NEAR(iv[0].from_m, crossing_m({-100, 500}, {1100, 500}, c[3], c[0]), 1e-6);
  EXPECT_NEAR(iv[0].to_m, crossing_m({-100, 500}, {1100, 500}, c[1], c[2]), 1e-6);
  EXPECT_NEAR(iv[0].to_m - iv[0].from_m, 1000.0, 1e-4);
  iv = clip({{100, 100}, {200, 100}, {200, 300}, {900, 300}});  // inside, three segments merged
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_DOUBLE_EQ(iv[0].from_m, 0.0);
  EXPECT_NEAR(iv[0].to_m, 1000.0, 1e-9);
  EXPECT_TRUE(clip({{-10, -10}, {-10, 2000}, {2000, 2000}}).empty());
}

TEST_F(ZonesClipBoundary, StartingInsideAndReentering) {
  const auto c = pz_->rings(0)[0];
  const auto iv = clip({{500, 500}, {500, 1500}, {600, 1500}, {600, 500}});
  ASSERT_EQ(iv.size(), 2u);
  EXPECT_DOUBLE_EQ(iv[0].from_m, 0.0);
  EXPECT_NEAR(iv[0].to_m, crossing_m({500, 500}, {500, 1500}, c[2], c[3]), 1e-6);
  EXPECT_NEAR(iv[1].from_m, 1100.0 + crossing_m({600, 1500}, {600, 500}, c[2], c[3]), 1e-6);
  EXPECT_NEAR(iv[1].to_m, 2100.0, 1e-9);
}

TEST_F(ZonesClipBoundary, AlongAnEdgeCountsInside) {
  // Exactly along the southern edge (its own vertices), entering and leaving along its line.
  const auto c = pz_->rings(0)[0];
  const Eigen::Vector2d dir = (c[1] - c[0]).normalized();
  const double edge_m = (c[1] - c[0]).norm();
  auto iv = clip({c[0], c[1]});
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_DOUBLE_EQ(iv[0].from_m, 0.0);
  EXPECT_NEAR(iv[0].to_m, edge_m, 1e-9);
  iv = clip({c[0] - 50.0 * dir, c[0], c[1], c[1] + 50.0 * dir});
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_NEAR(iv[0].from_m, 50.0, 1e-9);
  EXPECT_NEAR(iv[0].to_m, 50.0 + edge_m, 1e-9);
  // Along the edge then inwards: one stretch.
  iv = clip({c[0], c[1], Eigen::Vector2d(500, 500)});
  ASSERT_EQ(iv.size(), 1u);
  EXPECT_NEAR(iv[0].to_m, edge_m + (Eigen::Vector2d(500, 500) - c[1]).norm(), 1e-9);
}

TEST_F(ZonesClipBoundary, TouchingAVertexHasNoLength) {
  const Eigen::Vector2d corner = pz_->rings(0)[0][0];
  EXPECT_TRUE(
      clip({corner + Eigen::Vector2d(-100, 100), corner, corner + Eigen::Vector2d(-100, -100)}).empty());
  EXPECT_TRUE(pz_->contains(0, corner));
}

TEST_F(ZonesClipBoundary, ContainsAndDegenerateInput) {
  EXPECT_TRUE(pz_->contains(0, {500, 500}));
  EXPECT_FALSE(pz_->contains(0, {-1, 500}));
  EXPECT_FALSE(pz_->contains(1, {500, 500}));  // no such zone
  EXPECT_TRUE(clip({{500, 500}}).empty());
  EXPECT_TRUE(clip({{500, 500}, {500, 500}}).empty());
  EXPECT_EQ(pz_->size(), 1u);
}

TEST(ZonesClip, OrderedByStartThenZoneAndThreadSafe) {
  const ZoneSet set({zone_from_en("a", {{{{0, 0}, {100, 0}, {100, 100}, {0, 100}}, {}}}),
                     zone_from_en("b", {{{{50, 0}, {300, 0}, {300, 100}, {50, 100}}, {}}})});
  const auto pz = set.in_frame(urbantoll::map::LocalFrame(kLondon));
  const Path path = {{-10, 50}, {400, 50}};
  std::vector<ZoneInterval> ref;
  pz->clip(path, ref);
  ASSERT_EQ(ref.size(), 2u);
  EXPECT_EQ(ref[0].zone, 0u);
  EXPECT_EQ(ref[1].zone, 1u);
  EXPECT_NEAR(ref[1].from_m, 60.0, 1e-6);
  std::vector<std::thread> threads;
  std::vector<int> mismatches(4, 0);
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int k = 0; k < 200; ++k) {
        std::vector<ZoneInterval> got;
        pz->clip(path, got);
        if (got.size() != ref.size() || got[1].from_m != ref[1].from_m) ++mismatches[t];
      }
    });
  }
  for (auto& th : threads) th.join();
  for (int m : mismatches) EXPECT_EQ(m, 0);
}

}  // namespace
