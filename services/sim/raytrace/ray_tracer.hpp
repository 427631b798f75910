// Ray tracing of satellite signals against extruded buildings: the direct path and specular
// reflections on vertical facades (image method, up to 3 bounces, every leg checked for occlusion).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>

#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

/// One valid reflected path from the satellite (a plane wave) to the receiver.
struct ReflectedPath {
  int reflections = 0;                  // 1..3
  double extra_m = 0.0;                 // path length minus the direct path length (> 0)
  std::array<std::int32_t, 3> facade{-1, -1, -1};  // facade indices hit, receiver side first
};

/// Everything that reaches the receiver from one satellite.
struct TraceResult {
  static constexpr int kMaxPaths = 8;
  bool los = false;  // the direct path is not blocked
  int n_paths = 0;   // valid reflected paths kept, shortest extra path first
  std::array<ReflectedPath, kMaxPaths> paths{};
};

struct RayTracerOptions {
  int max_bounces = 3;
  double max_reflection_distance_m = 200.0;  // facades farther than this from the receiver are ignored
  double grid_cell_m = 20.0;                 // acceleration grid cell size
};

/// Built once per scene from the buildings; tracing is const and thread-safe.
class RayTracer {
 public:
  RayTracer(const std::vector<map::Building>& buildings, RayTracerOptions options = {});
  ~RayTracer();
  RayTracer(RayTracer&&) noexcept;
  RayTracer& operator=(RayTracer&&) noexcept;

  /// rx_enu_m: receiver in the map frame; to_sat: unit vector receiver -> satellite (ENU).
  TraceResult trace(const Eigen::Vector3d& rx_enu_m, const Eigen::Vector3d& to_sat) const;

  /// All satellites of one epoch for one receiver (shares the facade candidates).
  void trace_all(const Eigen::Vector3d& rx_enu_m, std::span<const Eigen::Vector3d> to_sat,
                 std::span<TraceResult> out) const;

  /// True when the receiver is inside a building footprint (not a valid receiver position).
  bool inside_building(const Eigen::Vector2d& en_m) const;

  std::size_t facade_count() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::sim
