#include "server/vehicle_registry.hpp"

namespace urbantoll::server {

VehicleState* VehicleRegistry::find(const std::string& id) {
  const auto it = vehicles_.find(id);
  return it == vehicles_.end() ? nullptr : &it->second;
}

VehicleState& VehicleRegistry::create(const std::string& id) {
  auto [it, inserted] = vehicles_.try_emplace(id);
  if (inserted) count_.store(vehicles_.size(), std::memory_order_relaxed);
  return it->second;
}

std::size_t VehicleRegistry::evict_idle(
    std::chrono::steady_clock::time_point cutoff, std::uint64_t answered,
    const std::function<void(const std::string&, const VehicleState&)>& on_evict) {
  std::size_t evicted = 0;
  for (auto it = vehicles_.begin(); it != vehicles_.end();) {
    if (it->second.last_seen < cutoff && it->second.store_ticket <= answered) {
      if (on_evict) on_evict(it->first, it->second);
      it = vehicles_.erase(it);
      ++evicted;
    } else {
      ++it;
    }
  }
  if (evicted > 0) {
    count_.store(vehicles_.size(), std::memory_order_relaxed);
    // An unordered_map keeps its bucket array at its peak size: rebuild it for what is left.
    if (vehicles_.size() < vehicles_.bucket_count() / 4) vehicles_.rehash(0);
  }
  return evicted;
}

}  // namespace urbantoll::server
