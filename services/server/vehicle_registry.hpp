// Per-vehicle state of one shard (used by that shard's worker only; the count is atomic for
// the metrics). Kept small: ordering checks, the writer bound to the vehicle, when it was last
// heard, and the vehicle's PositioningPipeline; idle vehicles are evicted.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>

#include "common/revised_fixes.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "server/writer_directory.hpp"

namespace urbantoll::server {

/// What a held fix needs to be stored once released: its epoch's sequence number, sent time and
/// store key.
struct HeldFixTag {
  std::uint64_t sequence = 0;
  double sent_time_s = 0.0;
  std::int64_t time_ns = 0;
};
using HeldFixes = service::RevisedFixes<HeldFixTag>;

struct VehicleState {
  std::uint64_t last_seq = 0;
  gnss::GpsTime last_time;                             // newest accepted epoch time
  std::chrono::steady_clock::time_point last_time_at;  // server clock when last_time was accepted
  std::chrono::steady_clock::time_point last_seen;     // server clock of its last accepted epoch
  WriterKey writer{};                                  // the DDS writer that speaks for this vehicle
  bool has_fix_instance = false;   // a fix was written: its DDS instance is unregistered at eviction
  std::uint64_t store_ticket = 0;  // of its last fix row: evicted only once the store answered it
  std::unique_ptr<gnss::PositioningPipeline> pipeline;  // created with the first accepted epoch
  std::unique_ptr<HeldFixes> held;  // --roads with a decoder lag: fixes awaiting their revision
};

class VehicleRegistry {
 public:
  /// The state of `id`, or nullptr: lookups never create a vehicle (a rejected epoch leaves none).
  VehicleState* find(const std::string& id);
  /// Creates the state of a vehicle whose first epoch was accepted.
  VehicleState& create(const std::string& id);
  std::size_t size() const { return count_.load(std::memory_order_relaxed); }
  /// Calls fn(id, state) for every vehicle.
  void for_each(const std::function<void(const std::string&, VehicleState&)>& fn);
  /// Removes every vehicle not heard since `cutoff` that holds no fix and whose last fix row the
  /// store has answered (store_ticket <= answered: its fix is published, so its DDS instance exists
  /// to unregister),
  /// calling on_evict(id, state) for each; returns how many. A vehicle that comes back starts
  /// afresh (new engine, checks from its next epoch).
  std::size_t evict_idle(std::chrono::steady_clock::time_point cutoff, std::uint64_t answered,
                         const std::function<void(const std::string&, const VehicleState&)>& on_evict);

 private:
  std::unordered_map<std::string, VehicleState> vehicles_;
  std::atomic<std::size_t> count_{0};
};

}  // namespace urbantoll::server
