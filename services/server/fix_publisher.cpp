#include "server/fix_publisher.hpp"

namespace urbantoll::server {

bool FixPublisher::publish(dds::PositionFix& fix) {
  if (writer_->write(&fix)) {
    metrics_.fixes_published.fetch_add(1, std::memory_order_relaxed);
    return true;
  }
  metrics_.fixes_publish_failed.fetch_add(1, std::memory_order_relaxed);
  return false;
}

void FixPublisher::forget(const std::string& vehicle_id) {
  dds::PositionFix key;
  key.vehicle_id(vehicle_id);
  if (writer_->unregister_instance(&key, eprosima::fastdds::dds::HANDLE_NIL) ==
      eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK)
    metrics_.fix_instances_unregistered.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace urbantoll::server
