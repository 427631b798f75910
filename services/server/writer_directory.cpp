#include "server/writer_directory.hpp"

#include <fastdds/rtps/builtin/data/WriterProxyData.h>

#include <algorithm>
#include <cstring>

namespace urbantoll::server {

namespace rtps = eprosima::fastrtps::rtps;

WriterKey writer_key(const rtps::InstanceHandle_t& handle) {
  WriterKey k{};
  std::memcpy(k.data(), handle.value, k.size());
  return k;
}

std::size_t WriterDirectory::KeyHash::operator()(const WriterKey& k) const noexcept {
  // FNV-1a over the 16 GUID bytes (prefix and entity id both vary between writers).
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint8_t b : k) {
    h ^= b;
    h *= 1099511628211ull;
  }
  return static_cast<std::size_t>(h);
}

void WriterDirectory::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                             rtps::WriterDiscoveryInfo&& info) {
  const rtps::WriterProxyData& w = info.info;
  if (w.topicName().to_string() != epoch_topic_) return;
  const WriterKey key = writer_key(rtps::InstanceHandle_t(w.guid()));
  if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER)
    remove(key);
  else
    record(key, w.m_qos.m_partition.names());
}

void WriterDirectory::record(const WriterKey& writer, std::vector<std::string> partitions) {
  // The default partition named explicitly ("") is no partition.
  partitions.erase(std::remove(partitions.begin(), partitions.end(), std::string()), partitions.end());
  std::lock_guard lock(mutex_);
  Entry& e = writers_[writer];
  if (e.departed) --departed_;  // the same GUID back in discovery
  e = Entry{std::move(partitions)};
}

void WriterDirectory::remove(const WriterKey& writer, Clock::time_point now) {
  std::lock_guard lock(mutex_);
  const auto it = writers_.find(writer);
  if (it == writers_.end() || it->second.departed) return;
  it->second.departed = true;
  it->second.departed_at = now;
  ++departed_;
  ++removals_;
  forget_departed(now);
}

void WriterDirectory::forget_departed(Clock::time_point now) {
  // Past the grace period, or the oldest beyond kMaxDeparted: one pass, only when a writer leaves.
  const bool over = departed_ > kMaxDeparted;
  Clock::time_point oldest = Clock::time_point::max();
  auto oldest_it = writers_.end();
  for (auto it = writers_.begin(); it != writers_.end();) {
    if (it->second.departed && now - it->second.departed_at > kDepartedGrace) {
      it = writers_.erase(it);
      --departed_;
      continue;
    }
    if (it->second.departed && it->second.departed_at < oldest) {
      oldest = it->second.departed_at;
      oldest_it = it;
    }
    ++it;
  }
  if (over && departed_ > kMaxDeparted && oldest_it != writers_.end()) {
    writers_.erase(oldest_it);
    --departed_;
  }
}

const WriterDirectory::Entry* WriterDirectory::find(const WriterKey& writer, Clock::time_point now) const {
  const auto it = writers_.find(writer);
  if (it == writers_.end()) return nullptr;
  if (it->second.departed && now - it->second.departed_at > kDepartedGrace) return nullptr;
  return &it->second;
}

WriterDirectory::Partitions WriterDirectory::names(const WriterKey& writer, std::string_view vehicle,
                                                   Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  const Entry* e = find(writer, now);
  if (!e) return Partitions::Unknown;
  const auto& p = e->partitions;
  if (p.empty()) return Partitions::None;
  return std::find(p.begin(), p.end(), vehicle) != p.end() ? Partitions::Named : Partitions::NotNamed;
}

bool WriterDirectory::alive(const WriterKey& writer) const {
  std::lock_guard lock(mutex_);
  const auto it = writers_.find(writer);
  return it != writers_.end() && !it->second.departed;
}

bool WriterDirectory::known(const WriterKey& writer, Clock::time_point now) const {
  std::lock_guard lock(mutex_);
  return find(writer, now) != nullptr;
}

std::size_t WriterDirectory::size() const {
  std::lock_guard lock(mutex_);
  return writers_.size() - departed_;
}

std::uint64_t WriterDirectory::removals() const {
  std::lock_guard lock(mutex_);
  return removals_;
}

}  // namespace urbantoll::server
