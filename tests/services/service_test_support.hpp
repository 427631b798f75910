// Shared helpers of the service tests: the UrbanNav Hong Kong 2019 drive (its first epochs and
// its navigation data), fakes of the store and the fix output, and a rig that runs one
// server::EpochProcessor on real components (writer directory, ephemeris book, metrics, ...).
#pragma once

#include <gtest/gtest.h>
#include <urbantoll.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "common/dds_convert.hpp"
#include "gnss/ephemeris/nav_store.hpp"
#include "gnss/integrity/thresholds.hpp"
#include "gnss/obs/observation.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "gnss/rinex/obs_reader.hpp"
#include "server/ephemeris_book.hpp"
#include "server/epoch_processor.hpp"
#include "server/fix_output.hpp"
#include "server/metrics.hpp"
#include "server/rejection_log.hpp"
#include "server/vehicle_allow_list.hpp"
#include "server/writer_directory.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::test {

inline std::string drive_file(const std::string& name) {
  return std::string(URBANTOLL_TEST_DATA) + "/urbannav-hk-tst-2019-drive/" + name;
}

/// The first 30 epochs of the drive (COM3_190428_124409.obs), read once.
inline const std::vector<gnss::ObsEpoch>& drive_epochs() {
  static const std::vector<gnss::ObsEpoch> epochs = [] {
    std::vector<gnss::ObsEpoch> v;
    gnss::RinexObsReader reader(drive_file("COM3_190428_124409.obs"));
    gnss::ObsEpoch e;
    while (v.size() < 30 && reader.next(e)) v.push_back(e);
    return v;
  }();
  return epochs;
}

/// GPS and BeiDou broadcast ephemerides of the drive's day (hksc1180.19n + .19b), read once.
inline const gnss::NavStore& drive_nav() {
  static const gnss::NavStore nav = [] {
    gnss::NavStore n;
    gnss::read_rinex_nav(drive_file("hksc1180.19n"), n);
    gnss::read_rinex_nav(drive_file("hksc1180.19b"), n);
    n.finalize();
    return n;
  }();
  return nav;
}

/// Epoch `i` of the drive as vehicle `id` publishes it with sequence number `seq`.
inline dds::GnssEpoch drive_sample(const std::string& id, std::uint64_t seq, std::size_t i) {
  dds::GnssEpoch s;
  service::to_dds(id, seq, drive_epochs().at(i), 0.0, s);
  return s;
}

/// The same epoch moved in time by `dt_s` (the observations are unchanged).
inline dds::GnssEpoch shifted(dds::GnssEpoch s, double dt_s) {
  gnss::ObsEpoch e;
  EXPECT_EQ(service::from_dds(s, e), service::EpochRejection::None);
  e.time += dt_s;
  e.stamp_s = e.time.tow_s();
  dds::GnssEpoch out;
  service::to_dds(s.vehicle_id().to_string(), s.sequence_number(), e, s.sent_time_s(), out);
  return out;
}

/// The server clock on the GPS scale (as the processor reads it; leap seconds ignored).
inline double gps_now_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count() -
         315964800.0;
}

/// Store that keeps the appended rows; tickets are 1, 2, ... and answered() is set by the test.
class FakeFixStore : public store::FixStore {
 public:
  std::uint64_t append(store::FixRecord record) override {
    rows.push_back(std::move(record));
    return rows.size();
  }
  std::uint64_t answered() const override { return answered_upto; }
  bool flush(std::chrono::milliseconds) override { return true; }
  std::uint64_t stored() const override { return rows.size(); }
  std::uint64_t duplicates() const override { return 0; }
  std::uint64_t failed() const override { return 0; }
  store::StoreHealth health() const override { return {}; }

  std::vector<store::FixRecord> rows;
  std::uint64_t answered_upto = 0;
};

/// Fix output that records what it was asked to do.
class FakeFixOutput : public server::FixOutput {
 public:
  bool publish(dds::PositionFix&) override {
    ++published;
    return true;
  }
  void forget(const std::string& vehicle_id) override { forgotten.push_back(vehicle_id); }

  int published = 0;
  std::vector<std::string> forgotten;
};

/// A writer GUID distinct for each n.
inline server::WriterKey writer(std::uint8_t n) {
  server::WriterKey k{};
  k.fill(0x5A);
  k[15] = n;
  return k;
}

/// One EpochProcessor with everything it talks to. Change `ctx` before the first send().
struct ProcessorRig {
  using Clock = std::chrono::steady_clock;

  FakeFixStore store;
  FakeFixOutput output;
  server::WriterDirectory writers{"urbantoll/GnssEpoch"};
  server::EphemerisBook ephemerides{drive_nav()};
  server::ServerMetrics metrics;
  server::RejectionLog log;
  server::VehicleAdmission admission{""};  // no allow-list: every valid id is admitted
  std::atomic<std::size_t> tracked{0};
  server::ProcessingContext ctx;
  std::unique_ptr<server::EpochProcessor> processor;

  ProcessorRig() {
    ctx.pipeline_options.mode = gnss::SolveMode::Track;
    ctx.thresholds = std::make_shared<const gnss::IntegrityThresholds>(
        ctx.pipeline_options.p_false_alarm, ctx.pipeline_options.p_missed_detection);
    ctx.admission = &admission;
    ctx.writers = &writers;
    ctx.metrics = &metrics;
    ctx.ephemerides = &ephemerides;
    ctx.publisher = &output;
    ctx.store = &store;
    ctx.log = &log;
    ctx.vehicles_tracked = &tracked;
  }

  server::EpochProcessor& proc() {
    if (!processor) processor = std::make_unique<server::EpochProcessor>(ctx);
    return *processor;
  }

  std::uint64_t rejected(service::EpochRejection r) const {
    return metrics.epochs_rejected[static_cast<std::size_t>(r)].load();
  }

  /// Processes one epoch; returns the reason it was rejected with (the counter that rose), or
  /// None when it was accepted (then it must have appended exactly one row).
  service::EpochRejection send(const dds::GnssEpoch& s, server::WriterKey from = {},
                               Clock::time_point taken = Clock::now()) {
    std::array<std::uint64_t, server::kRejectionReasons> before{};
    for (int r = 0; r < server::kRejectionReasons; ++r) before[r] = metrics.epochs_rejected[r].load();
    const std::size_t rows_before = store.rows.size();
    server::EpochItem item{s, taken, from};
    proc().process(item);
    for (int r = 0; r < server::kRejectionReasons; ++r) {
      if (metrics.epochs_rejected[r].load() != before[r]) {
        EXPECT_EQ(metrics.epochs_rejected[r].load(), before[r] + 1);
        EXPECT_EQ(store.rows.size(), rows_before) << "a rejected epoch appended a row";
        return static_cast<service::EpochRejection>(r);
      }
    }
    EXPECT_EQ(store.rows.size(), rows_before + 1) << "an accepted epoch must append one row";
    return service::EpochRejection::None;
  }
};

}  // namespace urbantoll::test

namespace urbantoll::service {
/// gtest prints rejections by name.
inline void PrintTo(EpochRejection r, std::ostream* os) { *os << to_string(r); }
}  // namespace urbantoll::service
