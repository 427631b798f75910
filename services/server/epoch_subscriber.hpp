// Takes GnssEpoch samples on its own thread (woken by the data-available listener, no work in
// Fast DDS threads) and hands them to the shard pool; waits when a shard queue is full, which
// lets the reliable DDS history absorb the stall.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <set>
#include <thread>

#include "server/data_signal.hpp"
#include "server/metrics.hpp"
#include "server/shard_pool.hpp"
#include "server/writer_directory.hpp"

namespace urbantoll::server {

/// Fast DDS 2.9 matches a discovered writer before it tells the participant listener about it, so
/// its first samples can arrive before WriterDirectory knows its partitions (under DDS Security
/// 4 of a vehicle's first 20 epochs were refused writer_mismatch). Discovery follows within
/// milliseconds; a new writer's first sample waits at most this long.
inline constexpr std::chrono::milliseconds kDiscoveryWait{500};

class EpochSubscriber {
 public:
  /// null_sink: take and count the samples only (bench/e2e_throughput.sh), the pool is unused.
  /// writers: when given, a sample of a writer discovery has not reported yet waits for it (up to
  /// kDiscoveryWait), so the writer rule sees the writer's partitions.
  EpochSubscriber(eprosima::fastdds::dds::DataReader* reader, ShardPool& pool, ServerMetrics& metrics,
                  bool null_sink = false, const WriterDirectory* writers = nullptr);
  ~EpochSubscriber();  // stop()
  EpochSubscriber(const EpochSubscriber&) = delete;
  EpochSubscriber& operator=(const EpochSubscriber&) = delete;
  /// Stops taking samples and joins the thread. Idempotent.
  void stop();
  /// Seconds from the first to the last valid sample taken (0 before two samples).
  double active_seconds() const;

 private:
  void run();
  void count_dds_rejections();
  void await_discovery(const WriterKey& writer);

  eprosima::fastdds::dds::DataReader* reader_;
  ShardPool& pool_;
  ServerMetrics& metrics_;
  bool null_sink_;
  std::atomic<std::int64_t> first_ns_{0}, last_ns_{0};  // steady clock, valid samples
  DataSignal signal_;
  std::atomic<bool> stopping_{false};
  std::chrono::steady_clock::time_point last_rejection_log_{};
  const WriterDirectory* writers_;
  std::set<WriterKey> awaited_;  // writers waited for once already (bounded: cleared at 4096)
  std::thread thread_;
};

}  // namespace urbantoll::server
