#include "sim/raytrace/reflections.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/raytrace/path_validation.hpp"
#include "sim/raytrace/ray_march.hpp"

namespace urbantoll::sim::raytrace {

namespace {

// Mirror of a horizontal direction in a vertical wall of unit normal n.
inline Eigen::Vector2d mirror(const Eigen::Vector2d& v, const Eigen::Vector2d& n) {
  return v - 2.0 * v.dot(n) * n;
}

inline int side_index(double s) { return s > 0.0 ? 0 : 1; }

// One node of the walk, counted from the sky: level 1 is the facade the satellite lights,
// level k the facade seen by the receiver. leaving is the backward ray's direction after the
// reflection at that level (towards the satellite side), entering the one before it.
struct Level {
  int orientation = -1;  // index into EpochCandidates::orientation
  double sign = 1.0;     // which side of that orientation faces the ray
  Eigen::Vector2d entering = Eigen::Vector2d::Zero();
};

struct WalkContext {
  const SceneView& scene;
  const EpochCandidates& cand;
  const Eigen::Vector2d& u_h;
  double cos_el;
  double tan_el;
  TraceResult& out;
  std::array<Level, 4> level{};  // 1-based
  // First hits of the receiver's own rays: different orientation sequences often give the same
  // direction (parallel walls: M M = I), and the first leg is the same trace.
  static constexpr int kCacheSize = 32;
  std::array<Eigen::Vector2d, kCacheSize> cached_dir{};
  std::array<Hit, kCacheSize> cached_hit{};
  int n_cached = 0;
};

Hit receiver_first_hit(WalkContext& ctx, const Ray2& ray, double s_max_m) {
  for (int i = 0; i < ctx.n_cached; ++i)
    if ((ctx.cached_dir[static_cast<std::size_t>(i)] - ray.dir).squaredNorm() < 1e-24)
      return ctx.cached_hit[static_cast<std::size_t>(i)];
  const Hit hit = first_hit(ctx.scene.grid, ctx.scene.facades, ray, s_max_m, -1);
  if (ctx.n_cached < WalkContext::kCacheSize) {
    ctx.cached_dir[static_cast<std::size_t>(ctx.n_cached)] = ray.dir;
    ctx.cached_hit[static_cast<std::size_t>(ctx.n_cached)] = hit;
    ++ctx.n_cached;
  }
  return hit;
}

// Traces the receiver's ray for the orientation sequence level[depth] (receiver side) ...
// level[1] (sky side), checking that each leg first hits a facade of the expected orientation
// and side within range, and that the last leg escapes to the sky.
void walk_path(WalkContext& ctx, int depth) {
  const SceneView& scene = ctx.scene;
  const double range_m = scene.max_reflection_distance_m;
  Ray2 ray;
  ray.origin = ctx.cand.rx_en_m;
  ray.z0_m = ctx.cand.rx_up_m;
  ray.tan_el = ctx.tan_el;
  ray.dir = ctx.level[static_cast<std::size_t>(depth)].entering;
  double travelled_m = 0.0;  // horizontal length of the legs so far
  std::int32_t previous = -1;
  ReflectedPath path;
  path.reflections = depth;
  bool exact = true;
  for (int lv = depth; lv >= 1; --lv) {
    const Level& want = ctx.level[static_cast<std::size_t>(lv)];
    const double from_rx_m = (ray.origin - ctx.cand.rx_en_m).norm();
    const Hit hit = lv == depth ? receiver_first_hit(ctx, ray, range_m)
                                : first_hit(scene.grid, scene.facades, ray, from_rx_m + range_m, previous);
    if (hit.facade < 0) return;
    const Facade& f = scene.facades[static_cast<std::size_t>(hit.facade)];
    if (f.orientation != ctx.cand.orientation[static_cast<std::size_t>(want.orientation)].id ||
        f.sign != want.sign)
      return;
    const Eigen::Vector2d point = ray.origin + hit.s_m * ray.dir;
    if ((point - ctx.cand.rx_en_m).norm() > range_m) return;
    travelled_m += hit.s_m;
    exact = exact && f.exact_orientation;
    path.facade[static_cast<std::size_t>(depth - lv)] = hit.facade;
    previous = hit.facade;
    ray.origin = point;
    ray.z0_m = ctx.cand.rx_up_m + travelled_m * ctx.tan_el;
    ray.dir = lv > 1 ? ctx.level[static_cast<std::size_t>(lv - 1)].entering : ctx.u_h;
  }
  if (!exact) {
    // Near-parallel facades were merged into one orientation: the walk used the class mirrors,
    // so the sequence is only a candidate; the exact image-method path decides.
    PathQuery q;
    q.rx_en_m = ctx.cand.rx_en_m;
    q.rx_up_m = ctx.cand.rx_up_m;
    q.u_h = ctx.u_h;
    q.tan_el = ctx.tan_el;
    q.cos_el = ctx.cos_el;
    q.max_reflection_distance_m = range_m;
    if (!validate_path(scene.grid, scene.facades, q,
                       std::span(path.facade.data(), static_cast<std::size_t>(depth)), path.extra_m))
      return;
    insert_path(ctx.out, path);
    return;
  }
  // Last leg: from the sky-side reflection point towards the satellite.
  if (first_hit(scene.grid, scene.facades, ray, std::numeric_limits<double>::infinity(), previous).facade >=
      0)
    return;
  // Unfolded, the path is a straight line of horizontal length travelled_m ending at the last
  // reflection point; the receiver's image sits travelled_m before it along u_h. For a plane
  // wave the extra length is the image's offset from the receiver along the 3D arrival direction.
  const Eigen::Vector2d image = ray.origin - travelled_m * ctx.u_h;
  path.extra_m = ctx.cos_el * (ctx.cand.rx_en_m - image).dot(ctx.u_h);
  insert_path(ctx.out, path);
}

// Depth-first over orientations from the sky side; every node is also tried as the receiver's
// facade (a path of that many reflections).
void expand(WalkContext& ctx, int depth, const Eigen::Vector2d& leaving) {
  for (int c = 0; c < ctx.cand.n; ++c) {
    const EpochOrientation& o = ctx.cand.orientation[static_cast<std::size_t>(c)];
    const double facing = o.normal.dot(leaving);
    if (facing == 0.0) continue;
    const double sign = facing > 0.0 ? 1.0 : -1.0;  // the side whose front the ray leaves from
    const int side = side_index(sign);
    if (!o.present[static_cast<std::size_t>(side)]) continue;
    Level& lv = ctx.level[static_cast<std::size_t>(depth)];
    lv.orientation = c;
    lv.sign = sign;
    lv.entering = mirror(leaving, o.normal);
    if (o.faces_rx[static_cast<std::size_t>(side)]) walk_path(ctx, depth);
    if (depth < ctx.scene.max_bounces) expand(ctx, depth + 1, lv.entering);
  }
}

}  // namespace

void insert_path(TraceResult& out, const ReflectedPath& path) {
  int pos = out.n_paths;
  while (pos > 0 && out.paths[static_cast<std::size_t>(pos - 1)].extra_m > path.extra_m) --pos;
  if (pos >= TraceResult::kMaxPaths) return;
  const int last = std::min(out.n_paths, TraceResult::kMaxPaths - 1);
  for (int k = last; k > pos; --k)
    out.paths[static_cast<std::size_t>(k)] = out.paths[static_cast<std::size_t>(k - 1)];
  out.paths[static_cast<std::size_t>(pos)] = path;
  out.n_paths = std::min(out.n_paths + 1, TraceResult::kMaxPaths);
}

void gather_candidates(const SceneView& scene, const Eigen::Vector3d& rx_enu_m, EpochCandidates& out) {
  out.rx_en_m = rx_enu_m.head<2>();
  out.rx_up_m = rx_enu_m.z();
  out.n = 0;
  out.dropped_orientations = 0;
  const FacadeGrid& g = scene.grid;
  if (g.nx == 0 || scene.max_bounces < 1) return;
  const double r = scene.max_reflection_distance_m;
  const Eigen::Vector2d rx = out.rx_en_m;
  if (rx.x() + r < g.min_en_m.x() || rx.y() + r < g.min_en_m.y() ||
      rx.x() - r > g.min_en_m.x() + g.nx * g.cell_m || rx.y() - r > g.min_en_m.y() + g.ny * g.cell_m)
    return;
  const int x0 = g.cell_x(rx.x() - r), x1 = g.cell_x(rx.x() + r);
  const int y0 = g.cell_y(rx.y() - r), y1 = g.cell_y(rx.y() + r);
  for (int iy = y0; iy <= y1; ++iy)
    for (int ix = x0; ix <= x1; ++ix) {
      const auto c = static_cast<std::size_t>(g.cell_index(ix, iy));
      if (g.cell_max_height_m[c] <= out.rx_up_m) continue;
      for (std::uint32_t k = g.facade_start[c]; k < g.facade_start[c + 1]; ++k) {
        const Facade& f = scene.facades[static_cast<std::size_t>(g.facade_ids[k])];
        if (f.height_m <= out.rx_up_m) continue;
        int slot = 0;
        while (slot < out.n && out.orientation[static_cast<std::size_t>(slot)].id != f.orientation) ++slot;
        const int side = side_index(f.sign);
        const bool faces = f.normal.dot(rx - f.a) > 0.0;
        if (slot < out.n) {
          // Already known: only flags that are still false need the distance test.
          auto& o = out.orientation[static_cast<std::size_t>(slot)];
          if (o.present[static_cast<std::size_t>(side)] &&
              (o.faces_rx[static_cast<std::size_t>(side)] || !faces))
            continue;
        }
        if (distance_to_segment(f, rx) > r) continue;
        if (slot == out.n) {
          if (out.n == kMaxEpochOrientations) {
            ++out.dropped_orientations;
            continue;
          }
          auto& o = out.orientation[static_cast<std::size_t>(out.n++)];
          o = EpochOrientation{};
          o.id = f.orientation;
          o.normal = scene.classes.normal[static_cast<std::size_t>(f.orientation)];
        }
        auto& o = out.orientation[static_cast<std::size_t>(slot)];
        o.present[static_cast<std::size_t>(side)] = true;
        if (faces) o.faces_rx[static_cast<std::size_t>(side)] = true;
      }
    }
}

void trace_reflections(const SceneView& scene, const EpochCandidates& cand, const Eigen::Vector2d& u_h,
                       double cos_el, double tan_el, TraceResult& out) {
  if (cand.n == 0 || scene.max_bounces < 1) return;
  WalkContext ctx{scene, cand, u_h, cos_el, tan_el, out, {}};
  expand(ctx, 1, u_h);
}

}  // namespace urbantoll::sim::raytrace
