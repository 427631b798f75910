// Writes PositionFix samples (DataWriter::write is thread-safe: every worker calls publish()).
#pragma once

#include <urbantoll.h>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <string>

#include "server/metrics.hpp"

namespace urbantoll::server {

class FixPublisher {
 public:
  FixPublisher(eprosima::fastdds::dds::DataWriter* writer, ServerMetrics& metrics)
      : writer_(writer), metrics_(metrics) {}
  bool publish(dds::PositionFix& fix);
  /// Unregisters the vehicle's instance (an evicted vehicle): readers see it NOT_ALIVE and the
  /// writer drops its per-instance state.
  void forget(const std::string& vehicle_id);

 private:
  eprosima::fastdds::dds::DataWriter* writer_;
  ServerMetrics& metrics_;
};

}  // namespace urbantoll::server
