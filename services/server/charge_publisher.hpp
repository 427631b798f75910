// Writes ChargeEvent samples, one call at a time (the generated type's key hashing is not
// thread-safe, as FixPublisher explains); called by the charge store once a record is committed.
#pragma once

#include <urbantoll.h>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <mutex>

#include "tolling/charging/charge_record.hpp"

namespace urbantoll::server {

/// The DDS form of a stored charge record.
void to_dds(const charging::ChargeRecord& r, dds::ChargeEvent& out);

class ChargePublisher {
 public:
  explicit ChargePublisher(eprosima::fastdds::dds::DataWriter* writer) : writer_(writer) {}
  /// False when DDS refused the sample (the record stays stored).
  bool publish(const charging::ChargeRecord& record);

 private:
  std::mutex mutex_;
  eprosima::fastdds::dds::DataWriter* writer_;
};

}  // namespace urbantoll::server
