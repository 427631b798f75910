#include "replay/outbox.hpp"

#include <algorithm>

namespace urbantoll::replay {

Outbox::Outbox(const std::vector<std::string>& vehicle_ids) : pending_(vehicle_ids.size()) {
  for (std::size_t i = 0; i < vehicle_ids.size(); ++i) index_.emplace(vehicle_ids[i], i);
}

void Outbox::sent(std::size_t vehicle, std::uint64_t seq, std::size_t epoch) {
  std::lock_guard lock(mutex_);
  auto& q = pending_[vehicle];
  if (!q.empty() && q.back().seq >= seq) return;  // a re-send: already pending
  q.push_back({vehicle, seq, epoch});
  ++outstanding_;
}

bool Outbox::answered(const std::string& vehicle_id, std::uint64_t seq) {
  std::lock_guard lock(mutex_);
  const auto it = index_.find(vehicle_id);
  if (it == index_.end()) return false;  // not one of ours
  auto& q = pending_[it->second];
  // Answers come mostly in order: the front is the usual match.
  const auto pos =
      std::lower_bound(q.begin(), q.end(), seq, [](const Pending& p, std::uint64_t s) { return p.seq < s; });
  if (pos == q.end() || pos->seq != seq) return false;
  q.erase(pos);
  --outstanding_;
  ++answered_;
  return true;
}

std::vector<Outbox::Pending> Outbox::unanswered() const {
  std::lock_guard lock(mutex_);
  std::vector<Pending> out;
  out.reserve(outstanding_);
  for (const auto& q : pending_) out.insert(out.end(), q.begin(), q.end());
  return out;
}

std::size_t Outbox::outstanding() const {
  std::lock_guard lock(mutex_);
  return outstanding_;
}

std::uint64_t Outbox::answered_total() const {
  std::lock_guard lock(mutex_);
  return answered_;
}

}  // namespace urbantoll::replay
