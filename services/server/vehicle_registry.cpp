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

void VehicleRegistry::for_each(const std::function<void(const std::string&, VehicleState&)>& fn) {
  for (auto& [id, v] : vehicles_) fn(id, v);
}

std::size_t VehicleRegistry::evict_idle(
    std::chrono::steady_clock::time_point cutoff, std::uint64_t answered,
    const std::function<void(const std::string&, const VehicleState&)>& on_evict) {
  std::size_t evicted = 0;
  for (auto it = vehicles_.begin(); it != vehicles_.end();) {
    const VehicleState& v = it->second;
    if (v.last_seen < cutoff && v.store_ticket <= answered && (!v.held || v.held->empty())) {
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
