// Worker threads with one bounded FIFO each; an epoch goes to the shard of its vehicle (hash of
// the id), so each vehicle is handled by one thread, in arrival order, without locks on its state.
// Each worker also runs its shard's periodic task (eviction) at least once a second.
#pragma once

#include <urbantoll.h>

#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string_view>
#include <thread>
#include <vector>

namespace urbantoll::server {

struct EpochItem {
  dds::GnssEpoch sample;
  std::chrono::steady_clock::time_point taken;  // when it left the DDS reader
  std::array<std::uint8_t, 16> writer{};        // GUID of the DDS writer that sent it
};

class ShardPool {
 public:
  using Handler = std::function<void(EpochItem&)>;
  using Tick = std::function<void(std::chrono::steady_clock::time_point now)>;
  /// handlers[i] runs on worker i (handlers.size() workers); ticks[i], when given, on the same
  /// worker after each batch and after a second without epochs.
  ShardPool(std::vector<Handler> handlers, std::size_t capacity_per_shard, std::vector<Tick> ticks = {});
  ~ShardPool();  // drain_and_stop()
  ShardPool(const ShardPool&) = delete;
  ShardPool& operator=(const ShardPool&) = delete;

  std::size_t shard_of(std::string_view vehicle_id) const;
  /// Queues the item on its shard; blocks while the shard queue is full. False once stopping.
  bool push(EpochItem&& item);
  /// Lets the workers finish every queued item, then joins them. Idempotent.
  void drain_and_stop();
  std::vector<std::size_t> depths() const;
  std::size_t size() const { return shards_.size(); }

 private:
  struct Shard {
    mutable std::mutex mutex;
    std::condition_variable not_empty, not_full;
    std::deque<EpochItem> queue;
    std::atomic<std::size_t> depth{0};
    bool closing = false;
    Handler handler;
    Tick tick;
    std::thread worker;
  };
  void run(Shard& s);

  std::size_t capacity_;
  std::vector<std::unique_ptr<Shard>> shards_;
};

}  // namespace urbantoll::server
