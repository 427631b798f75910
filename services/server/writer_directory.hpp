// Which DDS writers publish epochs, and in which partitions: filled from discovery (a participant
// listener), read by the shard workers to decide whether a writer may speak for a vehicle id.
#pragma once

#include <fastdds/rtps/common/InstanceHandle.h>

#include <array>
#include <chrono>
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

/// How long a departed writer's partitions still judge its samples: well beyond the seconds a
/// sample may wait between DDS and a shard worker behind a full queue.
inline constexpr std::chrono::seconds kDepartedGrace{30};
/// Departed writers remembered at most (a fleet of short-lived replays must not grow the map).
inline constexpr std::size_t kMaxDeparted = 4096;

class WriterDirectory : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit WriterDirectory(std::string epoch_topic) : epoch_topic_(std::move(epoch_topic)) {}

  /// Discovery thread: records writers of the epoch topic with their partitions; forgets removed ones.
  void on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant* participant,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override;

  using Clock = std::chrono::steady_clock;
  /// What discovery reports, also callable directly (tests): a writer and its partitions, or its
  /// removal (at `now`).
  void record(const WriterKey& writer, std::vector<std::string> partitions);
  void remove(const WriterKey& writer, Clock::time_point now = Clock::now());

  enum class Partitions { Unknown, None, Named, NotNamed };
  /// Whether `vehicle` is one of the writer's partitions (None: the writer has no partitions;
  /// Unknown: the writer is not known, or left more than kDepartedGrace before `now`). A writer
  /// that left still answers for a while: its samples already received are judged by the
  /// partitions it had (a replay that exits at once left while 19 of its 20 epochs still waited
  /// in the shard queue, and they were refused writer_mismatch).
  Partitions names(const WriterKey& writer, std::string_view vehicle,
                   Clock::time_point now = Clock::now()) const;
  /// Whether the writer is in discovery now (a departed writer is not).
  bool alive(const WriterKey& writer) const;
  /// Alive, or departed within the grace period.
  bool known(const WriterKey& writer, Clock::time_point now = Clock::now()) const;
  std::size_t size() const;  // writers in discovery now
  /// Changes each time a writer leaves: a worker re-checks its bindings only then.
  std::uint64_t removals() const;

 private:
  struct Entry {
    std::vector<std::string> partitions;
    bool departed = false;
    Clock::time_point departed_at{};
  };
  const Entry* find(const WriterKey& writer, Clock::time_point now) const;  // mutex_ held
  void forget_departed(Clock::time_point now);                              // mutex_ held
  struct KeyHash {
    std::size_t operator()(const WriterKey& k) const noexcept;
  };
  const std::string epoch_topic_;
  mutable std::mutex mutex_;
  std::unordered_map<WriterKey, Entry, KeyHash> writers_;
  std::size_t departed_ = 0;
  std::uint64_t removals_ = 0;
};

}  // namespace urbantoll::server
