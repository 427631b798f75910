// Per-vehicle state of one shard (used by that shard's worker only; the count is atomic for
// the metrics). Kept small: sequence/time checks, when it was last heard, and the vehicle's
// PositionEngine (~2.7 KB, created on the first accepted epoch); idle vehicles are evicted.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>

#include "gnss/solver/position_engine.hpp"

namespace urbantoll::server {

struct VehicleState {
  std::uint64_t last_seq = 0;
  bool has_seq = false;
  bool has_time = false;
  bool engine_has_iono = false;  // the engine was built with valid Klobuchar coefficients
  gnss::GpsTime last_time;
  std::chrono::steady_clock::time_point last_seen;  // server clock of its last epoch
  std::unique_ptr<gnss::PositionEngine> engine;
};

class VehicleRegistry {
 public:
  /// The state of `id`, created empty on first use.
  VehicleState& get(const std::string& id);
  std::size_t size() const { return count_.load(std::memory_order_relaxed); }
  /// Removes every vehicle not heard since `cutoff`, calling on_evict(id) for each; returns how
  /// many. A vehicle that comes back starts afresh (new engine, sequence checks from its next epoch).
  std::size_t evict_idle(std::chrono::steady_clock::time_point cutoff,
                         const std::function<void(const std::string&)>& on_evict);

 private:
  std::unordered_map<std::string, VehicleState> vehicles_;
  std::atomic<std::size_t> count_{0};
};

}  // namespace urbantoll::server
