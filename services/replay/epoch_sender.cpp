#include "replay/epoch_sender.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <thread>

#include "common/dds_convert.hpp"
#include "replay/fix_collector.hpp"

namespace urbantoll::replay {

EpochSender::EpochSender(ReplayParticipant& participant, const std::vector<Source>& sources,
                         const std::vector<Vehicle>& vehicles, Outbox* outbox, double retry_window_s)
    : participant_(participant),
      sources_(sources),
      vehicles_(vehicles),
      outbox_(outbox),
      retry_window_s_(retry_window_s),
      readers_seen_(participant.epoch_readers_matched()) {}

void EpochSender::write(dds::GnssEpoch& sample) {
  // A write blocks while the matched server has not acknowledged the writer's queue (a dead
  // server until its lease ends); it then fails with a timeout. Keep trying for the window.
  const auto first = std::chrono::steady_clock::now();
  while (!participant_.write(sample)) {
    ++retries_;
    const double waited_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - first).count();
    if (waited_s > retry_window_s_)
      throw std::runtime_error("DDS write of vehicle " + sample.vehicle_id().to_string() + " failed for " +
                               std::to_string(static_cast<int>(waited_s)) +
                               " s (no server acknowledged within the retry window)");
    if (retries_ == 1 || retries_ % 10 == 0)
      std::fprintf(stderr, "replay: the server does not acknowledge (write timed out); retrying\n");
  }
}

void EpochSender::resend_if_new_reader() {
  const std::uint64_t matched = participant_.epoch_readers_matched();
  if (!outbox_ || matched == readers_seen_) return;
  readers_seen_ = matched;
  // A new epoch reader: a server (re)started. It has none of the epochs the previous one did not
  // answer; send them again, in time order, before any new epoch (a restarted server orders each
  // vehicle's epochs by time; an epoch already stored is answered with the stored fix).
  std::vector<Outbox::Pending> pending = outbox_->unanswered();
  std::stable_sort(pending.begin(), pending.end(),
                   [this](const Outbox::Pending& a, const Outbox::Pending& b) {
                     return epoch_time_s(sources_[vehicles_[a.vehicle].source].epochs[a.epoch]) <
                            epoch_time_s(sources_[vehicles_[b.vehicle].source].epochs[b.epoch]);
                   });
  if (!pending.empty())
    std::fprintf(stderr, "replay: a new server reader matched: re-sending %zu unanswered epoch(s)\n",
                 pending.size());
  dds::GnssEpoch sample;
  for (const auto& p : pending) {
    const Vehicle& v = vehicles_[p.vehicle];
    service::to_dds(v.id, p.seq, sources_[v.source].epochs[p.epoch], wall_time_s(), sample);
    write(sample);
    ++resent_;
  }
}

void EpochSender::send(std::size_t vehicle, std::uint64_t seq, std::size_t epoch, dds::GnssEpoch& sample) {
  resend_if_new_reader();
  if (outbox_) outbox_->sent(vehicle, seq, epoch);
  write(sample);
}

void EpochSender::write_unkept(dds::GnssEpoch& sample) { write(sample); }

void EpochSender::wait_answers(double timeout_s) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int polls = 0;
  while (outbox_ && outbox_->outstanding() > 0 && std::chrono::steady_clock::now() < deadline) {
    resend_if_new_reader();
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    // Every 200 ms, take what the reader holds: a missed notification must not look like a loss.
    if (++polls % 10 == 0) participant_.poll_fixes();
  }
}

}  // namespace urbantoll::replay
