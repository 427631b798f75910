// Ray tracing of satellite signals against extruded buildings: the direct path and specular
// reflections on vertical facades (image method, up to 3 bounces, every leg checked for occlusion).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

/// One valid reflected path from the satellite (a plane wave) to the receiver.
struct ReflectedPath {
  int reflections = 0;                             // 1..3
  double extra_m = 0.0;                            // path length minus the direct path length (> 0)
  std::array<std::int32_t, 3> facade{-1, -1, -1};  // facade indices hit, receiver side first
};

/// Everything that reaches the receiver from one satellite.
struct TraceResult {
  static constexpr int kMaxPaths = 8;
  bool los = false;  // the direct path is not blocked
  int n_paths = 0;   // valid reflected paths kept, shortest extra path first
  std::array<ReflectedPath, kMaxPaths> paths{};
};

/// How reflections are searched (both report only exact, validated paths; docs/sim-raytrace.md).
enum class ReflectionSearch {
  Automatic,     // orientations when the scene has few orientation classes, else facade_beams
  Orientations,  // tree over wall orientations: fast on grid cities, ~K^bounces on irregular ones
  FacadeBeams,   // beams from the receiver's images through clipped facades, per epoch
};

struct RayTracerOptions {
  int max_bounces = 3;  // clamped to 0..3
  // Reflection points farther than this (horizontally) from the receiver are ignored.
  double max_reflection_distance_m = 200.0;
  double grid_cell_m = 20.0;  // acceleration grid cell size
  // Facades whose normals are parallel within this angle share one mirror orientation in the
  // reflection search, whose cost grows with the cube of the orientations near the receiver.
  // Paths are always exact (checked by the image method); merged orientations may miss some
  // (see docs/sim-raytrace.md). 0 (or ~1e-9) makes the search complete.
  double orientation_tolerance_rad = 0.035;  // 2 degrees
  ReflectionSearch search = ReflectionSearch::Automatic;
};

/// Geometry of one facade (a footprint edge extruded from up = 0 to height_m); facades are
/// numbered in building order, then footprint edge order (edge i joins vertex i to i + 1).
struct FacadeInfo {
  Eigen::Vector2d a_en_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d b_en_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d normal_en = Eigen::Vector2d::Zero();  // unit, out of the building
  double height_m = 0.0;
  std::int32_t building = -1;  // index into the buildings the tracer was built from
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

  /// The search trace and trace_all use (automatic resolved for this scene).
  ReflectionSearch search() const;

  /// The facade that ReflectedPath::facade indices refer to (throws std::out_of_range).
  FacadeInfo facade(std::size_t index) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::sim
