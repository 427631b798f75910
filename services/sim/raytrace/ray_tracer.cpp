#include "sim/raytrace/ray_tracer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sim/raytrace/facade_grid.hpp"
#include "sim/raytrace/facades.hpp"
#include "sim/raytrace/ray_march.hpp"
#include "sim/raytrace/reflections.hpp"

namespace urbantoll::sim {

using raytrace::EpochCandidates;
using raytrace::SceneView;

struct RayTracer::Impl {
  RayTracerOptions options;
  std::vector<map::Building> buildings;  // footprints, for inside_building
  std::vector<raytrace::Facade> facades;
  raytrace::OrientationClasses classes;
  raytrace::FacadeGrid grid;

  SceneView view() const {
    return SceneView{grid, facades, classes, options.max_reflection_distance_m,
                     std::clamp(options.max_bounces, 0, 3)};
  }

  TraceResult trace_one(const EpochCandidates& cand, const Eigen::Vector3d& to_sat) const {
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
    ray.origin = cand.rx_en_m;
    ray.dir = u_h;
    ray.z0_m = cand.rx_up_m;
    ray.tan_el = tan_el;
    result.los =
        raytrace::first_hit(grid, facades, ray, std::numeric_limits<double>::infinity(), -1).facade < 0;
    raytrace::trace_reflections(view(), cand, u_h, cos_el, tan_el, result);
    return result;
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
}

RayTracer::~RayTracer() = default;
RayTracer::RayTracer(RayTracer&&) noexcept = default;
RayTracer& RayTracer::operator=(RayTracer&&) noexcept = default;

TraceResult RayTracer::trace(const Eigen::Vector3d& rx_enu_m, const Eigen::Vector3d& to_sat) const {
  EpochCandidates cand;
  raytrace::gather_candidates(impl_->view(), rx_enu_m, cand);
  return impl_->trace_one(cand, to_sat);
}

void RayTracer::trace_all(const Eigen::Vector3d& rx_enu_m, std::span<const Eigen::Vector3d> to_sat,
                          std::span<TraceResult> out) const {
  if (out.size() < to_sat.size()) throw std::invalid_argument("ray tracer: output span too short");
  EpochCandidates cand;
  raytrace::gather_candidates(impl_->view(), rx_enu_m, cand);
  for (std::size_t i = 0; i < to_sat.size(); ++i) out[i] = impl_->trace_one(cand, to_sat[i]);
}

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
