#include "server/fix_publisher.hpp"

#include <spdlog/spdlog.h>

#include "common/log_escape.hpp"

namespace urbantoll::server {

bool FixPublisher::publish(dds::PositionFix& fix) {
  std::lock_guard lock(mutex_);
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
  std::unique_lock lock(mutex_);
  const auto rc = writer_->unregister_instance(&key, eprosima::fastdds::dds::HANDLE_NIL);
  lock.unlock();
  if (rc == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    metrics_.fix_instances_unregistered.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  spdlog::warn("fix instance of vehicle \"{}\" not unregistered: DDS return code {}",
               service::log_escape(vehicle_id), rc());
}

}  // namespace urbantoll::server
