#include "common/dds_security.hpp"

#include <stdexcept>

namespace urbantoll::service {

void apply_security(const SecurityOptions& options, eprosima::fastdds::dds::DomainParticipantQos&) {
  if (!options.enabled()) return;
  throw std::runtime_error("DDS Security: not implemented yet");  // the security helper replaces this file
}

}  // namespace urbantoll::service
