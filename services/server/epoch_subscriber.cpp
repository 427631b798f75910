#include "server/epoch_subscriber.hpp"

#include <spdlog/spdlog.h>

#include <cstring>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>

namespace urbantoll::server {

namespace fdds = eprosima::fastdds::dds;

EpochSubscriber::EpochSubscriber(fdds::DataReader* reader, ShardPool& pool, ServerMetrics& metrics,
                                 bool null_sink, const WriterDirectory* writers)
    : reader_(reader), pool_(pool), metrics_(metrics), null_sink_(null_sink), writers_(writers) {
  reader_->set_listener(&signal_, fdds::StatusMask::data_available());
  thread_ = std::thread([this] { run(); });
}

EpochSubscriber::~EpochSubscriber() { stop(); }

void EpochSubscriber::stop() {
  if (stopping_.exchange(true)) return;
  reader_->set_listener(nullptr);
  signal_.notify();
  if (thread_.joinable()) thread_.join();
}

double EpochSubscriber::active_seconds() const {
  return static_cast<double>(last_ns_.load() - first_ns_.load()) * 1e-9;
}

void EpochSubscriber::count_dds_rejections() {
  // Samples the reader refused (its instance limit: more vehicles than it has room for) never
  // reach take(): counted and logged here, not lost in silence.
  fdds::SampleRejectedStatus st;
  if (reader_->get_sample_rejected_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) return;
  if (st.total_count_change == 0) return;
  metrics_.dds_samples_rejected.fetch_add(st.total_count_change, std::memory_order_relaxed);
  const auto now = std::chrono::steady_clock::now();
  if (now - last_rejection_log_ < std::chrono::seconds(1)) return;
  last_rejection_log_ = now;
  spdlog::error(
      "DDS epoch reader refused {} sample(s) ({} in all; last reason: {}): more vehicles than its "
      "{} instances (see --max-vehicles)",
      st.total_count_change, st.total_count,
      st.last_reason == fdds::REJECTED_BY_INSTANCES_LIMIT ? "instances limit"
      : st.last_reason == fdds::REJECTED_BY_SAMPLES_LIMIT ? "samples limit"
                                                          : "samples per instance limit",
      reader_->get_qos().resource_limits().max_instances);
}

void EpochSubscriber::await_discovery(const WriterKey& writer) {
  if (!writers_ || writers_->known(writer) || awaited_.count(writer)) return;
  if (awaited_.size() >= 4096) awaited_.clear();
  awaited_.insert(writer);
  const auto deadline = std::chrono::steady_clock::now() + kDiscoveryWait;
  while (!writers_->known(writer) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

void EpochSubscriber::run() {
  // Taken in batches with loans: each take walks the reader history (Fast DDS 2.9), so one
  // sample per call fell behind at a few thousand epochs/s and the history grew.
  fdds::LoanableSequence<dds::GnssEpoch> data;
  fdds::SampleInfoSeq infos;
  while (!stopping_.load()) {
    signal_.wait_for(std::chrono::milliseconds(200));
    count_dds_rejections();
    while (!stopping_.load()) {
      if (reader_->take(data, infos, 512) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) break;
      const auto taken = std::chrono::steady_clock::now();
      const std::int64_t taken_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(taken.time_since_epoch()).count();
      bool open = true;
      for (fdds::LoanableCollection::size_type i = 0; i < infos.length() && open; ++i) {
        if (!infos[i].valid_data) continue;  // instance disposed / unregistered
        metrics_.epochs_received.fetch_add(1, std::memory_order_relaxed);
        if (first_ns_.load(std::memory_order_relaxed) == 0) first_ns_.store(taken_ns);
        last_ns_.store(taken_ns, std::memory_order_relaxed);
        if (null_sink_) continue;  // count only
        EpochItem item;
        item.sample = data[i];
        item.taken = taken;
        std::memcpy(item.writer.data(), infos[i].publication_handle.value, item.writer.size());
        await_discovery(item.writer);
        open = pool_.push(std::move(item));
      }
      reader_->return_loan(data, infos);
      if (!open) return;
    }
  }
}

}  // namespace urbantoll::server
