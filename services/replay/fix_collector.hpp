// Receives PositionFix samples on the replay's reader: counts them per vehicle, measures the
// epoch -> fix latency (receive wall time - epoch_sent_time_s, same machine) and keeps the fixes
// to write as CSV when asked.
#pragma once

#include <urbantoll.h>

#include <condition_variable>
#include <cstddef>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "replay/outbox.hpp"

namespace urbantoll::replay {

/// Wall-clock seconds (system clock) as stamped into sent_time_s.
double wall_time_s();

class FixCollector : public eprosima::fastdds::dds::DataReaderListener {
 public:
  /// keep: store the fixes (of `only_vehicle`, or all when empty) for write_csv(). With an outbox,
  /// only the first fix answering an epoch this replay sent counts (a re-sent epoch is answered
  /// again; a fix for an epoch it never sent is not its own); the outbox must outlive this object.
  FixCollector(bool keep, std::string only_vehicle, Outbox* outbox = nullptr);

  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

  /// Blocks until `count` fixes were received or timeout_s passed; the number received.
  std::size_t wait_for(std::size_t count, double timeout_s);
  std::size_t received() const;
  /// Fixes not counted: repeated answers, or answers to epochs this replay did not send.
  std::size_t ignored() const;
  /// Wall-clock time (wall_time_s) at which the last fix arrived, 0 before any.
  double last_arrival_s() const;
  std::map<std::string, std::size_t> per_vehicle() const;
  /// Latency percentile in milliseconds (q in [0, 1]); 0 without samples.
  double latency_ms(double q) const;
  /// Writes the kept fixes in `urbantoll solve`'s CSV layout, ordered by vehicle then sequence.
  void write_csv(const std::string& path) const;

 private:
  const bool keep_;
  const std::string only_vehicle_;
  Outbox* const outbox_;
  std::size_t ignored_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::size_t received_ = 0;
  double last_arrival_s_ = 0.0;
  std::map<std::string, std::size_t> per_vehicle_;
  std::vector<double> latencies_ms_;
  std::vector<dds::PositionFix> kept_;
};

}  // namespace urbantoll::replay
