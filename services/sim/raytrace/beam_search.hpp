// Reflection search over facades by beam tracing from the receiver: wedges from its images through
// clipped facade segments, shared by all satellites of an epoch, then exact image-method checks.
#pragma once

#include <Eigen/Core>
#include <span>

#include "sim/raytrace/reflections.hpp"

namespace urbantoll::sim::raytrace {

/// At most this many facades near the receiver take part in the beam search (the rest occlude).
inline constexpr int kMaxBeamFacades = 4096;
/// Geometric candidates kept per satellite (the shortest extra paths); they are validated in
/// order of extra path until TraceResult::kMaxPaths valid ones are found.
inline constexpr int kMaxBeamCandidates = 96;
/// Satellites handled by one walk of the beam tree.
inline constexpr int kBeamBatch = 16;

/// Counters of one beam search (for tests and benchmarks).
struct BeamStats {
  long nodes = 0;               // wedges built (facade sequences geometrically possible)
  long candidates = 0;          // (sequence, satellite) pairs passing the analytic checks
  long validated = 0;           // image-method validations run (with occlusion marches)
  long dropped_facades = 0;     // facades ignored because kMaxBeamFacades was reached
  long dropped_candidates = 0;  // candidates evicted from a full buffer
  long incomplete = 0;          // satellites whose buffer overflowed before kMaxPaths valid paths
};

/// Adds the reflected paths (1..scene.max_bounces) of every satellite to out[i] (los already set;
/// out[i].n_paths = 0). Satellites at or below the horizon or at the zenith are skipped.
void trace_reflections_beams(const SceneView& scene, const Eigen::Vector3d& rx_enu_m,
                             std::span<const Eigen::Vector3d> to_sat, std::span<TraceResult> out,
                             BeamStats* stats = nullptr);

}  // namespace urbantoll::sim::raytrace
