#include "sim/raytrace/beam_search.hpp"

#include <algorithm>
#include <array>
#include <bitset>
#include <cmath>
#include <cstdint>
#include <limits>

#include "sim/raytrace/path_validation.hpp"

namespace urbantoll::sim::raytrace {

namespace {

// Slack of the conservative geometric tests (metres, or metres per metre of direction): a
// candidate that passes them only by this much is decided by the exact validation.
constexpr double kSlackM = 1e-7;

inline double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// Horizontal distance from p to the segment [x0, x1].
inline double point_segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& x0,
                                     const Eigen::Vector2d& x1) {
  const Eigen::Vector2d e = x1 - x0;
  const double len2 = e.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - x0).dot(e) / len2, 0.0, 1.0) : 0.0;
  return (x0 + t * e - p).norm();
}

// The directions from apex through the segment [x0, x1] (counter-clockwise from x0 to x1):
// every backward ray that reflects on the facades of the sequence so far, unfolded.
struct Wedge {
  Eigen::Vector2d apex = Eigen::Vector2d::Zero();  // the receiver's image in all facades so far
  Eigen::Vector2d x0 = Eigen::Vector2d::Zero(), x1 = Eigen::Vector2d::Zero();
  Eigen::Vector2d left = Eigen::Vector2d::Zero(), right = Eigen::Vector2d::Zero();  // unit, apex -> x0/x1
  std::int32_t facade = -1;
};

struct Candidate {
  std::array<std::int32_t, 3> seq{-1, -1, -1};
  int depth = 0;
  double extra_m = 0.0;
};

struct SatelliteState {
  Eigen::Vector2d u = Eigen::Vector2d::UnitX();
  double cos_el = 1.0, tan_el = 0.0;
  int n = 0;
  bool overflowed = false;
  std::array<Candidate, kMaxBeamCandidates> cand{};
};

struct Search {
  explicit Search(const SceneView& view) : scene(view) {}
  const SceneView& scene;
  Eigen::Vector2d rx = Eigen::Vector2d::Zero();
  double rx_up_m = 0.0;
  double tan_el_min = 0.0;
  int n_near = 0;
  std::array<std::int32_t, kMaxBeamFacades> near{};
  // near as a set (facade ids below kNearSetSize; larger scenes test the range instead).
  static constexpr std::size_t kNearSetSize = 65536;
  std::bitset<kNearSetSize> is_near;
  int n_sat = 0;
  std::array<SatelliteState, kBeamBatch> sat{};
  std::array<std::size_t, kBeamBatch> sat_index{};
  std::array<Wedge, 4> level{};  // 1-based, receiver side first
  BeamStats stats;
};

// Facades within range of the receiver and taller than it, each listed once (in the first scanned
// cell its bounding box overlaps).
void gather_near(Search& s) {
  const FacadeGrid& g = s.scene.grid;
  s.n_near = 0;
  if (g.nx == 0) return;
  const double r = s.scene.max_reflection_distance_m;
  const Eigen::Vector2d rx = s.rx;
  if (rx.x() + r < g.min_en_m.x() || rx.y() + r < g.min_en_m.y() ||
      rx.x() - r > g.min_en_m.x() + g.nx * g.cell_m || rx.y() - r > g.min_en_m.y() + g.ny * g.cell_m)
    return;
  const int x0 = g.cell_x(rx.x() - r), x1 = g.cell_x(rx.x() + r);
  const int y0 = g.cell_y(rx.y() - r), y1 = g.cell_y(rx.y() + r);
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) {
      const auto c = static_cast<std::size_t>(g.cell_index(ix, iy));
      if (g.cell_max_height_m[c] <= s.rx_up_m) continue;
      for (std::uint32_t k = g.facade_start[c]; k < g.facade_start[c + 1]; ++k) {
        const std::int32_t id = g.facade_ids[k];
        const Facade& f = s.scene.facades[static_cast<std::size_t>(id)];
        if (f.height_m <= s.rx_up_m) continue;
        const int fx = std::max(x0, g.cell_x(std::min(f.a.x(), f.b.x())));
        const int fy = std::max(y0, g.cell_y(std::min(f.a.y(), f.b.y())));
        if (fx != ix || fy != iy) continue;  // listed in an earlier cell of the scan
        if (distance_to_segment(f, rx) > r) continue;
        if (s.n_near == kMaxBeamFacades) {
          ++s.stats.dropped_facades;
          continue;
        }
        s.near[static_cast<std::size_t>(s.n_near++)] = id;
        if (static_cast<std::size_t>(id) < Search::kNearSetSize) s.is_near.set(static_cast<std::size_t>(id));
      }
    }
}

// Clips facade g to the wedge w (from the far side of w's facade); false when nothing is left.
// depth 1 has no parent wedge: the receiver sees the whole facade.
bool make_child(const Search& s, const Wedge* parent, std::int32_t g_id, Wedge& child) {
  const Facade& g = s.scene.facades[static_cast<std::size_t>(g_id)];
  const Eigen::Vector2d apex = parent != nullptr ? parent->apex : s.rx;
  // The unfolded ray arrives on the front of g iff the apex is in front of g's line.
  if (g.normal.dot(apex - g.a) <= kSlackM) return false;
  double t0 = 0.0, t1 = 1.0;
  const Eigen::Vector2d e = g.b - g.a;
  // Keeps h(t) = h0 + t (h1 - h0) >= -slack.
  auto clip = [&](double h0, double h1) {
    const double d = h1 - h0;
    if (d == 0.0) return h0 >= -kSlackM;
    const double t = (-kSlackM - h0) / d;
    if (d > 0.0)
      t0 = std::max(t0, t);
    else
      t1 = std::min(t1, t);
    return t0 <= t1;
  };
  if (parent != nullptr) {
    const Facade& f = s.scene.facades[static_cast<std::size_t>(parent->facade)];
    if (!clip(cross2(parent->left, g.a - apex), cross2(parent->left, g.b - apex))) return false;
    if (!clip(cross2(g.a - apex, parent->right), cross2(g.b - apex, parent->right))) return false;
    if (!clip(f.normal.dot(g.a - f.a), f.normal.dot(g.b - f.a))) return false;
  }
  Eigen::Vector2d x0 = g.a + t0 * e, x1 = g.a + t1 * e;
  if ((x1 - x0).squaredNorm() < 1e-18) return false;
  if (point_segment_distance(s.rx, x0, x1) > s.scene.max_reflection_distance_m + kSlackM) return false;
  // The reflection point on g is at least this far (unfolded) from the receiver, so it rises at
  // least to rx_up + that * tan(lowest elevation) and must stay below g's top.
  if (s.rx_up_m + point_segment_distance(apex, x0, x1) * s.tan_el_min > g.height_m + kSlackM) return false;
  child.apex = apex - 2.0 * (apex - g.a).dot(g.normal) * g.normal;
  if (cross2(x0 - child.apex, x1 - child.apex) < 0.0) std::swap(x0, x1);
  child.x0 = x0;
  child.x1 = x1;
  child.left = (x0 - child.apex).normalized();
  child.right = (x1 - child.apex).normalized();
  child.facade = g_id;
  return true;
}

// Keeps the kMaxBeamCandidates shortest candidates of a satellite.
void add_candidate(Search& s, SatelliteState& st, const Candidate& c) {
  if (st.n < kMaxBeamCandidates) {
    st.cand[static_cast<std::size_t>(st.n++)] = c;
    return;
  }
  st.overflowed = true;
  ++s.stats.dropped_candidates;
  int worst = 0;
  for (int i = 1; i < st.n; ++i)
    if (st.cand[static_cast<std::size_t>(i)].extra_m > st.cand[static_cast<std::size_t>(worst)].extra_m)
      worst = i;
  if (st.cand[static_cast<std::size_t>(worst)].extra_m > c.extra_m)
    st.cand[static_cast<std::size_t>(worst)] = c;
}

void expand(Search& s, int depth);

// Every satellite whose direction lies in the wedge gives a candidate path ending at its facade.
void test_satellites(Search& s, int depth) {
  const Wedge& w = s.level[static_cast<std::size_t>(depth)];
  const Facade& f = s.scene.facades[static_cast<std::size_t>(w.facade)];
  for (int i = 0; i < s.n_sat; ++i) {
    SatelliteState& st = s.sat[static_cast<std::size_t>(i)];
    if (f.normal.dot(st.u) <= 0.0) continue;  // the satellite does not light this facade
    if (cross2(w.left, st.u) < -kSlackM || cross2(st.u, w.right) < -kSlackM) continue;
    // Unfolded length to the last reflection point: it must be below the facade's top.
    const Eigen::Vector2d e = w.x1 - w.x0;
    const double den = cross2(st.u, e);
    if (den != 0.0) {
      const double len_m = cross2(w.x0 - w.apex, e) / den;
      if (s.rx_up_m + len_m * st.tan_el > f.height_m + kSlackM) continue;
    }
    Candidate c;
    c.depth = depth;
    for (int j = 1; j <= depth; ++j)
      c.seq[static_cast<std::size_t>(j - 1)] = s.level[static_cast<std::size_t>(j)].facade;
    c.extra_m = st.cos_el * (s.rx - w.apex).dot(st.u);
    ++s.stats.candidates;
    add_candidate(s, st, c);
  }
}

void visit(Search& s, int depth, const Wedge* parent, std::int32_t id) {
  if (!make_child(s, parent, id, s.level[static_cast<std::size_t>(depth)])) return;
  ++s.stats.nodes;
  test_satellites(s, depth);
  if (depth < s.scene.max_bounces) expand(s, depth + 1);
}

// Children of level depth - 1: the facades near the receiver at depth 1, then the graph's
// successors of the parent's facade (when the scene has a graph), taller than the receiver.
void expand(Search& s, int depth) {
  if (depth == 1) {
    for (int k = 0; k < s.n_near; ++k) visit(s, 1, nullptr, s.near[static_cast<std::size_t>(k)]);
    return;
  }
  const Wedge* parent = &s.level[static_cast<std::size_t>(depth - 1)];
  if (s.scene.graph != nullptr) {
    const bool use_set = s.scene.facades.size() <= Search::kNearSetSize && s.stats.dropped_facades == 0;
    for (const std::int32_t id : s.scene.graph->after(parent->facade)) {
      if (use_set ? !s.is_near.test(static_cast<std::size_t>(id))
                  : s.scene.facades[static_cast<std::size_t>(id)].height_m <= s.rx_up_m)
        continue;
      visit(s, depth, parent, id);
    }
    return;
  }
  for (int k = 0; k < s.n_near; ++k) {
    const std::int32_t id = s.near[static_cast<std::size_t>(k)];
    if (id != parent->facade) visit(s, depth, parent, id);
  }
}

// Validates a satellite's candidates, shortest extra path first, until kMaxPaths are valid.
void resolve(Search& s, const SatelliteState& st, TraceResult& out) {
  std::array<int, kMaxBeamCandidates> order{};
  for (int i = 0; i < st.n; ++i) order[static_cast<std::size_t>(i)] = i;
  std::sort(order.begin(), order.begin() + st.n, [&](int a, int b) {
    return st.cand[static_cast<std::size_t>(a)].extra_m < st.cand[static_cast<std::size_t>(b)].extra_m;
  });
  PathQuery q;
  q.rx_en_m = s.rx;
  q.rx_up_m = s.rx_up_m;
  q.u_h = st.u;
  q.tan_el = st.tan_el;
  q.cos_el = st.cos_el;
  q.max_reflection_distance_m = s.scene.max_reflection_distance_m;
  for (int i = 0; i < st.n && out.n_paths < TraceResult::kMaxPaths; ++i) {
    const Candidate& c = st.cand[static_cast<std::size_t>(order[static_cast<std::size_t>(i)])];
    ReflectedPath path;
    path.reflections = c.depth;
    path.facade = c.seq;
    ++s.stats.validated;
    if (!validate_path(s.scene.grid, s.scene.facades, q,
                       std::span(c.seq.data(), static_cast<std::size_t>(c.depth)), path.extra_m))
      continue;
    insert_path(out, path);
  }
  if (st.overflowed && out.n_paths < TraceResult::kMaxPaths) ++s.stats.incomplete;
}

}  // namespace

void trace_reflections_beams(const SceneView& scene, const Eigen::Vector3d& rx_enu_m,
                             std::span<const Eigen::Vector3d> to_sat, std::span<TraceResult> out,
                             BeamStats* stats) {
  if (scene.max_bounces < 1 || to_sat.empty()) return;
  Search s(scene);
  s.rx = rx_enu_m.head<2>();
  s.rx_up_m = rx_enu_m.z();
  gather_near(s);
  for (std::size_t first = 0; first < to_sat.size() && s.n_near > 0; first += kBeamBatch) {
    s.n_sat = 0;
    s.tan_el_min = std::numeric_limits<double>::infinity();
    for (std::size_t i = first; i < std::min(to_sat.size(), first + kBeamBatch); ++i) {
      const Eigen::Vector3d& v = to_sat[i];
      const double horizontal = v.head<2>().norm();
      const double norm = v.norm();
      if (!(norm > 0.0) || !(v.z() > 0.0) || horizontal < 1e-12 * norm) continue;
      SatelliteState& st = s.sat[static_cast<std::size_t>(s.n_sat)];
      st.u = v.head<2>() / horizontal;
      st.tan_el = v.z() / horizontal;
      st.cos_el = horizontal / norm;
      st.n = 0;
      st.overflowed = false;
      s.tan_el_min = std::min(s.tan_el_min, st.tan_el);
      s.sat_index[static_cast<std::size_t>(s.n_sat++)] = i;
    }
    if (s.n_sat == 0) continue;
    expand(s, 1);
    for (int k = 0; k < s.n_sat; ++k)
      resolve(s, s.sat[static_cast<std::size_t>(k)], out[s.sat_index[static_cast<std::size_t>(k)]]);
  }
  if (stats != nullptr) {
    stats->nodes += s.stats.nodes;
    stats->candidates += s.stats.candidates;
    stats->validated += s.stats.validated;
    stats->dropped_facades += s.stats.dropped_facades;
    stats->dropped_candidates += s.stats.dropped_candidates;
    stats->incomplete += s.stats.incomplete;
  }
}

}  // namespace urbantoll::sim::raytrace
