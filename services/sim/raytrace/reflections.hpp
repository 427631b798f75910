// Specular reflections on vertical facades by the image method, walked as a tree over wall
// orientations: a sequence of mirror orientations fixes the receiver's ray, traced leg by leg.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "sim/raytrace/facade_graph.hpp"
#include "sim/raytrace/facade_grid.hpp"
#include "sim/raytrace/facades.hpp"
#include "sim/raytrace/ray_tracer.hpp"

namespace urbantoll::sim::raytrace {

/// At most this many distinct wall orientations around one receiver take part in reflections;
/// facades of further orientations (scanned later) still occlude but are never reflectors.
inline constexpr int kMaxEpochOrientations = 64;

/// The scene as the reflection search sees it.
struct SceneView {
  const FacadeGrid& grid;
  const std::vector<Facade>& facades;
  const OrientationClasses& classes;
  double max_reflection_distance_m;
  int max_bounces;
  const FacadeGraph* graph;  // for the facade beams (nullptr: every facade near the receiver)
};

/// One orientation present near the receiver; index 0 of the flags is the class normal's side
/// (Facade::sign = +1), index 1 the opposite side.
struct EpochOrientation {
  Eigen::Vector2d normal = Eigen::Vector2d::UnitX();
  std::int32_t id = -1;
  std::array<bool, 2> present{false, false};   // a facade within range, taller than the receiver
  std::array<bool, 2> faces_rx{false, false};  // ... whose front also faces the receiver
};

/// Per receiver and epoch, shared by all satellites: which orientations can reflect.
struct EpochCandidates {
  Eigen::Vector2d rx_en_m = Eigen::Vector2d::Zero();
  double rx_up_m = 0.0;
  int n = 0;
  int dropped_orientations = 0;  // facades ignored because kMaxEpochOrientations was reached
  std::array<EpochOrientation, kMaxEpochOrientations> orientation{};
};

/// Scans the grid cells within max_reflection_distance_m of the receiver.
void gather_candidates(const SceneView& scene, const Eigen::Vector3d& rx_enu_m, EpochCandidates& out);

/// Adds every valid path of 1..max_bounces reflections for the satellite whose horizontal
/// direction is u_h (unit) at elevation el > 0 to out (kept sorted, at most kMaxPaths).
void trace_reflections(const SceneView& scene, const EpochCandidates& cand, const Eigen::Vector2d& u_h,
                       double cos_el, double tan_el, TraceResult& out);

/// Inserts a path into the result, shortest extra path first, dropping the longest when full.
void insert_path(TraceResult& out, const ReflectedPath& path);

}  // namespace urbantoll::sim::raytrace
