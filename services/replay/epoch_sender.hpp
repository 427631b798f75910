// Writes the fleet's epochs as a vehicle's on-board unit would: every epoch is kept until the
// server answers it; a write that times out is retried (the server may be restarting), and when
// a new server reader appears, every unanswered epoch is sent again, in order, before new ones.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "replay/fleet.hpp"
#include "replay/outbox.hpp"
#include "replay/replay_participant.hpp"

namespace urbantoll::replay {

class EpochSender {
 public:
  /// retry_window_s: how long a write may keep failing before the replay gives up. outbox: where
  /// sent epochs wait for their answer; null when no fix is read (nothing could answer them: they
  /// are neither kept nor re-sent).
  EpochSender(ReplayParticipant& participant, const std::vector<Source>& sources,
              const std::vector<Vehicle>& vehicles, Outbox* outbox, double retry_window_s);

  /// Sends epoch `epoch` of vehicle `vehicle` under sequence `seq` (re-sending first if a new
  /// server appeared); throws std::runtime_error once writes failed for the whole retry window.
  void send(std::size_t vehicle, std::uint64_t seq, std::size_t epoch, dds::GnssEpoch& sample);
  /// Writes a sample that is not kept (an injected bad sample), with the same retries.
  void write_unkept(dds::GnssEpoch& sample);
  /// Waits until every kept epoch is answered or `timeout_s` passed, re-sending to a new server.
  void wait_answers(double timeout_s);
  std::uint64_t resent() const { return resent_; }
  std::uint64_t write_retries() const { return retries_; }

 private:
  void resend_if_new_reader();
  void write(dds::GnssEpoch& sample);

  ReplayParticipant& participant_;
  const std::vector<Source>& sources_;
  const std::vector<Vehicle>& vehicles_;
  Outbox* outbox_;
  double retry_window_s_;
  std::uint64_t readers_seen_;
  std::uint64_t resent_ = 0, retries_ = 0;
};

}  // namespace urbantoll::replay
