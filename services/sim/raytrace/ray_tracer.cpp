#include "sim/raytrace/ray_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/raytrace/beam_search.hpp"
#include "sim/raytrace/facade_grid.hpp"
#include "sim/raytrace/facades.hpp"
#include "sim/raytrace/ray_march.hpp"
#include "sim/raytrace/reflections.hpp"

namespace urbantoll::sim {

using raytrace::EpochCandidates;
using raytrace::SceneView;

namespace {
// automatic: the orientation tree costs ~K^bounces for K orientations near the receiver; with
// this many classes or fewer in the whole scene it beats the facade beams (docs/sim-raytrace.md).
constexpr std::size_t kMaxClassesForOrientationTree = 8;
}  // namespace

struct RayTracer::Impl {
  RayTracerOptions options;
  std::vector<map::Building> buildings;  // footprints, for inside_building
  std::vector<raytrace::Facade> facades;
  raytrace::OrientationClasses classes;
  raytrace::FacadeGrid grid;
  raytrace::FacadeGraph graph;  // built for the facade beams only
  ReflectionSearch search = ReflectionSearch::Orientations;

  SceneView view() const {
    return SceneView{grid,
                     facades,
                     classes,
                     options.max_reflection_distance_m,
                     std::clamp(options.max_bounces, 0, 3),
                     search == ReflectionSearch::FacadeBeams ? &graph : nullptr};
  }

  // LOS only, or LOS and the orientation tree's reflections when cand is given.
  TraceResult trace_one(const EpochCandidates* cand_or_null, const Eigen::Vector3d& rx_enu_m,
                        const Eigen::Vector3d& to_sat) const {
    TraceResult result;
    const double horizontal = to_sat.head<2>().norm();
    const double norm = to_sat.norm();
    if (!(norm > 0.0) || !(to_sat.z() > 0.0)) return result;  // at or below the horizon: ground
    if (horizontal < 1e-12 * norm) {
      result.los = true;  // zenith: nothing above a receiver outside the footprints
      return result;
    }
    const Eigen::Vector2d u_h = to_sat.head<2>() / horizontal;
    const double tan_el = to_sat.z() / horizontal;
    const double cos_el = horizontal / norm;
    raytrace::Ray2 ray;
    ray.origin = rx_enu_m.head<2>();
    ray.dir = u_h;
    ray.z0_m = rx_enu_m.z();
    ray.tan_el = tan_el;
    result.los =
        raytrace::first_hit(grid, facades, ray, std::numeric_limits<double>::infinity(), -1).facade < 0;
    if (cand_or_null != nullptr)
      raytrace::trace_reflections(view(), *cand_or_null, u_h, cos_el, tan_el, result);
    return result;
  }

  void trace_all(const Eigen::Vector3d& rx_enu_m, std::span<const Eigen::Vector3d> to_sat,
                 std::span<TraceResult> out) const {
    if (search == ReflectionSearch::FacadeBeams) {
      for (std::size_t i = 0; i < to_sat.size(); ++i) out[i] = trace_one(nullptr, rx_enu_m, to_sat[i]);
      raytrace::trace_reflections_beams(view(), rx_enu_m, to_sat, out);
      return;
    }
    EpochCandidates cand;
    raytrace::gather_candidates(view(), rx_enu_m, cand);
    for (std::size_t i = 0; i < to_sat.size(); ++i) out[i] = trace_one(&cand, rx_enu_m, to_sat[i]);
  }
};

RayTracer::RayTracer(const std::vector<map::Building>& buildings, RayTracerOptions options)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.max_reflection_distance_m >= 0.0))
    throw std::invalid_argument("ray tracer: max_reflection_distance_m must be >= 0");
  if (!(options.orientation_tolerance_rad >= 0.0))
    throw std::invalid_argument("ray tracer: orientation_tolerance_rad must be >= 0");
  impl_->options = options;
  impl_->buildings = buildings;
  impl_->facades = raytrace::extract_facades(buildings);
  impl_->classes = raytrace::classify_orientations(impl_->facades, options.orientation_tolerance_rad);
  impl_->grid = raytrace::build_facade_grid(impl_->facades, buildings, options.grid_cell_m);
  impl_->search = options.search;
  if (impl_->search == ReflectionSearch::Automatic)
    impl_->search = impl_->classes.normal.size() <= kMaxClassesForOrientationTree
                        ? ReflectionSearch::Orientations
                        : ReflectionSearch::FacadeBeams;
  if (impl_->search == ReflectionSearch::FacadeBeams && options.max_bounces >= 2)
    impl_->graph = raytrace::build_facade_graph(impl_->facades, 2.0 * options.max_reflection_distance_m);
}

RayTracer::~RayTracer() = default;
RayTracer::RayTracer(RayTracer&&) noexcept = default;
RayTracer& RayTracer::operator=(RayTracer&&) noexcept = default;

TraceResult RayTracer::trace(const Eigen::Vector3d& rx_enu_m, const Eigen::Vector3d& to_sat) const {
  TraceResult result;
  impl_->trace_all(rx_enu_m, std::span(&to_sat, 1), std::span(&result, 1));
  return result;
}

void RayTracer::trace_all(const Eigen::Vector3d& rx_enu_m, std::span<const Eigen::Vector3d> to_sat,
                          std::span<TraceResult> out) const {
  if (out.size() < to_sat.size()) throw std::invalid_argument("ray tracer: output span too short");
  impl_->trace_all(rx_enu_m, to_sat, out);
}

ReflectionSearch RayTracer::search() const { return impl_->search; }

bool RayTracer::inside_building(const Eigen::Vector2d& en_m) const {
  const auto& g = impl_->grid;
  if (g.nx == 0) return false;
  if (en_m.x() < g.min_en_m.x() || en_m.y() < g.min_en_m.y() || en_m.x() > g.min_en_m.x() + g.nx * g.cell_m ||
      en_m.y() > g.min_en_m.y() + g.ny * g.cell_m)
    return false;
  const auto c = static_cast<std::size_t>(g.cell_index(g.cell_x(en_m.x()), g.cell_y(en_m.y())));
  for (std::uint32_t k = g.building_start[c]; k < g.building_start[c + 1]; ++k) {
    const auto& poly = impl_->buildings[static_cast<std::size_t>(g.building_ids[k])].footprint_en_m;
    // Crossing number of a ray towards +east.
    bool inside = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      const Eigen::Vector2d& p = poly[i];
      const Eigen::Vector2d& q = poly[j];
      if ((p.y() > en_m.y()) != (q.y() > en_m.y())) {
        const double x = p.x() + (en_m.y() - p.y()) / (q.y() - p.y()) * (q.x() - p.x());
        if (en_m.x() < x) inside = !inside;
      }
    }
    if (inside) return true;
  }
  return false;
}

std::size_t RayTracer::facade_count() const { return impl_->facades.size(); }

FacadeInfo RayTracer::facade(std::size_t index) const {
  const auto& f = impl_->facades.at(index);
  FacadeInfo info;
  info.a_en_m = f.a;
  info.b_en_m = f.b;
  info.normal_en = f.normal;
  info.height_m = f.height_m;
  info.building = f.building;
  return info;
}

}  // namespace urbantoll::sim
