// Which DDS writers publish epochs, and in which partitions: filled from discovery (a participant
// listener), read by the shard workers to decide whether a writer may speak for a vehicle id.
#pragma once

#include <fastdds/rtps/common/InstanceHandle.h>

#include <array>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace urbantoll::server {

/// A writer's identity as DDS gives it with every sample (SampleInfo::publication_handle: its GUID).
using WriterKey = std::array<std::uint8_t, 16>;
WriterKey writer_key(const eprosima::fastrtps::rtps::InstanceHandle_t& handle);

class WriterDirectory : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit WriterDirectory(std::string epoch_topic) : epoch_topic_(std::move(epoch_topic)) {}

  /// Discovery thread: records writers of the epoch topic with their partitions; forgets removed ones.
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

  /// What discovery reports, also callable directly (tests): a writer and its partitions, or its
  /// removal.
  void record(const WriterKey& writer, std::vector<std::string> partitions);
  void remove(const WriterKey& writer);

  enum class Partitions { Unknown, None, Named, NotNamed };
  /// Whether `vehicle` is one of the writer's partitions (None: the writer has no partitions;
  /// Unknown: the writer is not (or no longer) known).
  Partitions names(const WriterKey& writer, std::string_view vehicle) const;
  bool alive(const WriterKey& writer) const;
  std::size_t size() const;
  /// Changes each time a writer leaves: a worker re-checks its bindings only then.
  std::uint64_t removals() const;

 private:
  struct Entry {
    std::vector<std::string> partitions;
  };
  struct KeyHash {
    std::size_t operator()(const WriterKey& k) const noexcept;
  };
  const std::string epoch_topic_;
  mutable std::mutex mutex_;
  std::unordered_map<WriterKey, Entry, KeyHash> writers_;
  std::uint64_t removals_ = 0;
};

}  // namespace urbantoll::server
