// Writes PositionFix samples and unregisters evicted vehicles' instances, one call at a time:
// DataWriter::write is thread-safe, but the instance key is computed before the writer's lock, in
// the generated type's getKey, which hashes into one MD5 state and buffer per type object.
// Concurrent calls (the store thread publishing, a worker evicting) corrupted it: wrong instance
// handles (2-3 of 10000 unregisters refused) and a heap corruption (glibc abort in sysmalloc).
#pragma once

#include <urbantoll.h>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <mutex>
#include <string>

#include "server/fix_output.hpp"
#include "server/metrics.hpp"

namespace urbantoll::server {

class FixPublisher final : public FixOutput {
 public:
  FixPublisher(eprosima::fastdds::dds::DataWriter* writer, ServerMetrics& metrics)
      : writer_(writer), metrics_(metrics) {}
  bool publish(dds::PositionFix& fix) override;
  /// Unregisters the vehicle's instance (an evicted vehicle): readers see it NOT_ALIVE and the
  /// writer drops its per-instance state.
  void forget(const std::string& vehicle_id) override;

 private:
  std::mutex mutex_;  // one writer call at a time (see above)
  eprosima::fastdds::dds::DataWriter* writer_;
  ServerMetrics& metrics_;
};

}  // namespace urbantoll::server
