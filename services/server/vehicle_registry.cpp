#include "server/vehicle_registry.hpp"

namespace urbantoll::server {

VehicleState& VehicleRegistry::get(const std::string& id) {
  auto [it, inserted] = vehicles_.try_emplace(id);
  if (inserted) count_.store(vehicles_.size(), std::memory_order_relaxed);
  return it->second;
}

std::size_t VehicleRegistry::evict_idle(std::chrono::steady_clock::time_point cutoff,
                                        const std::function<void(const std::string&)>& on_evict) {
  std::size_t evicted = 0;
  for (auto it = vehicles_.begin(); it != vehicles_.end();) {
    if (it->second.last_seen < cutoff) {
      if (on_evict) on_evict(it->first);
      it = vehicles_.erase(it);
      ++evicted;
    } else {
      ++it;
    }
  }
  if (evicted > 0) count_.store(vehicles_.size(), std::memory_order_relaxed);
  return evicted;
}

}  // namespace urbantoll::server
