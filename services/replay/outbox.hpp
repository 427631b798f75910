// Epochs a vehicle sent and the server has not answered yet (its fix acknowledges that the epoch
// is stored): kept to be re-sent, in order, when a server (re)appears. Thread-safe.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

namespace urbantoll::replay {

class Outbox {
 public:
  /// One slot per vehicle id, by index.
  explicit Outbox(const std::vector<std::string>& vehicle_ids);

  struct Pending {
    std::size_t vehicle;
    std::uint64_t seq;
    std::size_t epoch;  // index in the vehicle's source
  };
  /// Main thread: the epoch was written.
  void sent(std::size_t vehicle, std::uint64_t seq, std::size_t epoch);
  /// Fix reader thread: the server answered (vehicle id, sequence). True the first time only
  /// (a re-sent epoch is answered again with the stored fix).
  bool answered(const std::string& vehicle_id, std::uint64_t seq);
  /// Every unanswered epoch, each vehicle's in the order sent.
  std::vector<Pending> unanswered() const;
  std::size_t outstanding() const;
  std::uint64_t answered_total() const;

 private:
  mutable std::mutex mutex_;
  std::unordered_map<std::string, std::size_t> index_;
  std::vector<std::deque<Pending>> pending_;  // per vehicle, ascending seq
  std::size_t outstanding_ = 0;
  std::uint64_t answered_ = 0;
};

}  // namespace urbantoll::replay
