// Deterministic random numbers for scenes: std::mt19937_64 (fully specified by the standard)
// with uniforms derived from its raw 64-bit outputs, independent of <random>'s distributions.
#pragma once

#include <cstdint>
#include <random>

namespace urbantoll::sim {

class SceneRng {
 public:
  explicit SceneRng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1) from the top 53 bits of one engine output.
  double uniform01() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi) (lo when hi <= lo).
  double uniform(double lo, double hi) { return hi > lo ? lo + (hi - lo) * uniform01() : lo; }
  /// True with probability p.
  bool chance(double p) { return uniform01() < p; }

 private:
  std::mt19937_64 engine_;
};

}  // namespace urbantoll::sim
