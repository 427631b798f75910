#include "server/shard_pool.hpp"

#include <utility>

namespace urbantoll::server {

ShardPool::ShardPool(std::vector<Handler> handlers, std::size_t capacity_per_shard, std::vector<Tick> ticks)
    : capacity_(capacity_per_shard < 1 ? 1 : capacity_per_shard) {
  for (std::size_t i = 0; i < handlers.size(); ++i) {
    auto s = std::make_unique<Shard>();
    s->handler = std::move(handlers[i]);
    if (i < ticks.size()) s->tick = std::move(ticks[i]);
    shards_.push_back(std::move(s));
  }
  for (auto& s : shards_) s->worker = std::thread([this, p = s.get()] { run(*p); });
}

ShardPool::~ShardPool() { drain_and_stop(); }

std::size_t ShardPool::shard_of(std::string_view vehicle_id) const {
  // FNV-1a: stable across runs and standard libraries (std::hash is not).
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : vehicle_id) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return static_cast<std::size_t>(h % shards_.size());
}

bool ShardPool::push(EpochItem&& item) {
  Shard& s = *shards_[shard_of(item.sample.vehicle_id().to_string())];
  std::unique_lock lock(s.mutex);
  s.not_full.wait(lock, [&] { return s.queue.size() < capacity_ || s.closing; });
  if (s.closing) return false;
  s.queue.push_back(std::move(item));
  s.depth.store(s.queue.size(), std::memory_order_relaxed);
  lock.unlock();
  s.not_empty.notify_one();
  return true;
}

void ShardPool::drain_and_stop() {
  for (auto& s : shards_) {
    {
      std::lock_guard lock(s->mutex);
      s->closing = true;
    }
    s->not_empty.notify_all();
    s->not_full.notify_all();
  }
  for (auto& s : shards_)
    if (s->worker.joinable()) s->worker.join();
}

std::vector<std::size_t> ShardPool::depths() const {
  std::vector<std::size_t> d;
  d.reserve(shards_.size());
  for (const auto& s : shards_) d.push_back(s->depth.load(std::memory_order_relaxed));
  return d;
}

void ShardPool::run(Shard& s) {
  std::deque<EpochItem> batch;
  for (;;) {
    {
      std::unique_lock lock(s.mutex);
      s.not_empty.wait_for(lock, std::chrono::seconds(1), [&] { return !s.queue.empty() || s.closing; });
      if (s.queue.empty() && s.closing) return;  // closing and drained
      batch.swap(s.queue);
      s.depth.store(0, std::memory_order_relaxed);
    }
    if (!batch.empty()) {
      s.not_full.notify_all();
      for (auto& item : batch) s.handler(item);
      batch.clear();
    }
    if (s.tick) s.tick(std::chrono::steady_clock::now());
  }
}

}  // namespace urbantoll::server
