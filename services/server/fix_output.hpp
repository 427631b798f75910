// Where the server's fixes go once stored: published to the vehicles (DDS: FixPublisher), and
// the vehicle instances forgotten at eviction. An interface, so the epoch processor is tested alone.
#pragma once

#include <urbantoll.h>

#include <string>

namespace urbantoll::server {

class FixOutput {
 public:
  virtual ~FixOutput() = default;
  /// Publishes a stored fix; false if it could not be sent (counted by the implementation).
  virtual bool publish(dds::PositionFix& fix) = 0;
  /// The vehicle was evicted: release what its fixes hold (its DDS instance).
  virtual void forget(const std::string& vehicle_id) = 0;
};

}  // namespace urbantoll::server
