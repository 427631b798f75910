// Deterministic random numbers for the simulator: std::mt19937_64 raw outputs turned into
// uniform and normal variates by our own transforms (std distributions differ between libraries).
#pragma once

#include <cstdint>
#include <random>

namespace urbantoll::sim {

class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  /// A seed for an independent stream: (run seed, stream kind, index) mixed by SplitMix64, so a
  /// vehicle's numbers do not depend on how many other vehicles or streams there are.
  static std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t kind, std::uint64_t index);

  std::uint64_t bits() { return engine_(); }
  /// Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [0, n) (n > 0), by rejection (no modulo bias).
  std::uint64_t below(std::uint64_t n);
  /// Standard normal, Box-Muller (two variates per pair of uniforms, the second one cached).
  double normal();
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::mt19937_64 engine_;
  double cached_ = 0.0;
  bool has_cached_ = false;
};

/// Kinds of random streams (one independent stream per kind and vehicle / satellite).
enum class StreamKind : std::uint64_t {
  Atmosphere = 1,
  Traffic = 2,
  Clock = 3,
  Noise = 4,
  Carrier = 5,
};

}  // namespace urbantoll::sim
