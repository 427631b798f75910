#include "replay/fix_collector.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>

#include "cli/fix_writer.hpp"
#include "replay/fix_from_dds.hpp"

namespace urbantoll::replay {

namespace fdds = eprosima::fastdds::dds;

double wall_time_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

FixCollector::FixCollector(bool keep, std::string only_vehicle, Outbox* outbox)
    : keep_(keep), only_vehicle_(std::move(only_vehicle)), outbox_(outbox) {}

void FixCollector::on_data_available(fdds::DataReader* reader) {
  // Batches with loans, one lock and one wake-up per batch: taking one sample at a time (each
  // take walks the reader's instances) fell behind the server at full replay speed.
  fdds::LoanableSequence<dds::PositionFix> data;
  fdds::SampleInfoSeq infos;
  while (reader->take(data, infos, 256) == eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK) {
    const double now = wall_time_s();
    {
      std::lock_guard lock(mutex_);
      for (fdds::LoanableCollection::size_type i = 0; i < infos.length(); ++i) {
        if (!infos[i].valid_data) continue;
        const dds::PositionFix& fix = data[i];
        if (outbox_ && !outbox_->answered(fix.vehicle_id().to_string(), fix.sequence_number())) {
          ++ignored_;
          continue;
        }
        ++received_;
        last_arrival_s_ = now;
        if (fix.epoch_sent_time_s() > 0.0 && std::isfinite(fix.epoch_sent_time_s()))
          latencies_ms_.push_back((now - fix.epoch_sent_time_s()) * 1e3);
        std::string id = fix.vehicle_id().to_string();
        if (keep_ && (only_vehicle_.empty() || id == only_vehicle_)) kept_.push_back(fix);
        ++per_vehicle_[std::move(id)];
      }
    }
    reader->return_loan(data, infos);
    changed_.notify_all();
  }
}

std::size_t FixCollector::wait_for(std::size_t count, double timeout_s) {
  std::unique_lock lock(mutex_);
  changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return received_ >= count; });
  return received_;
}

std::size_t FixCollector::received() const {
  std::lock_guard lock(mutex_);
  return received_;
}

std::size_t FixCollector::ignored() const {
  std::lock_guard lock(mutex_);
  return ignored_;
}

double FixCollector::last_arrival_s() const {
  std::lock_guard lock(mutex_);
  return last_arrival_s_;
}

std::map<std::string, std::size_t> FixCollector::per_vehicle() const {
  std::lock_guard lock(mutex_);
  return per_vehicle_;
}

double FixCollector::latency_ms(double q) const {
  std::vector<double> v;
  {
    std::lock_guard lock(mutex_);
    v = latencies_ms_;
  }
  if (v.empty()) return 0.0;
  const auto k = static_cast<std::size_t>(std::clamp(q, 0.0, 1.0) * static_cast<double>(v.size() - 1) + 0.5);
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

void FixCollector::write_csv(const std::string& path) const {
  std::vector<const dds::PositionFix*> rows;
  std::lock_guard lock(mutex_);
  rows.reserve(kept_.size());
  for (const auto& f : kept_) rows.push_back(&f);
  std::sort(rows.begin(), rows.end(), [](const dds::PositionFix* a, const dds::PositionFix* b) {
    const int c = std::strcmp(a->vehicle_id().c_str(), b->vehicle_id().c_str());
    return c != 0 ? c < 0 : a->sequence_number() < b->sequence_number();
  });
  SegmentNumbers segments;
  cli::FixWriter writer(path);
  writer.set_segment_names([&segments](std::uint32_t key) { return segments.name(key); });
  for (const auto* f : rows) writer.write(fix_from_dds(*f, segments.key_of(f->segment_id().to_string())));
  writer.close();
}

}  // namespace urbantoll::replay
