// Server counters and latency histograms (atomics, no global registry) and their Prometheus
// text exposition. Gauges owned elsewhere (queue depths, vehicles) are read through callbacks.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "common/dds_convert.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::server {

/// Fixed-bucket latency histogram in seconds; observe() is lock-free.
class LatencyHistogram {
 public:
  static constexpr std::array<double, 16> kBounds{1e-5, 2.5e-5, 5e-5,   1e-4, 2.5e-4, 5e-4, 1e-3, 2.5e-3,
                                                  5e-3, 1e-2,   2.5e-2, 5e-2, 0.1,    0.25, 0.5,  1.0};
  void observe(double seconds);
  /// Appends the _bucket, _sum and _count lines with the given label set (e.g. stage="solve").
  void render(std::string& out, const std::string& name, const std::string& labels) const;
  std::uint64_t count() const { return count_.load(std::memory_order_relaxed); }

 private:
  std::array<std::atomic<std::uint64_t>, kBounds.size() + 1> buckets_{};  // last = +Inf
  std::atomic<std::uint64_t> count_{0};
  std::atomic<std::uint64_t> sum_ns_{0};
};

constexpr int kRejectionReasons = service::kEpochRejectionCount;

struct ServerMetrics {
  std::atomic<std::uint64_t> epochs_received{0};
  std::array<std::atomic<std::uint64_t>, kRejectionReasons> epochs_rejected{};  // by EpochRejection
  std::atomic<std::uint64_t> epochs_without_ephemeris{0};  // accepted, no satellite had an ephemeris
  std::atomic<std::uint64_t> fixes_published{0};
  std::atomic<std::uint64_t> fixes_publish_failed{0};
  std::atomic<std::uint64_t> fixes_stored{0};  // copied from the store
  std::atomic<std::uint64_t> ephemerides{0};
  std::atomic<std::uint64_t> ephemerides_rejected{0};
  std::atomic<std::uint64_t> ionosphere{0};
  std::atomic<std::uint64_t> vehicles_evicted{0};
  std::atomic<std::uint64_t> fix_instances_unregistered{0};
  std::atomic<std::uint64_t> allow_list_reloads{0};
  std::atomic<std::uint64_t> allow_list_reload_errors{0};
  std::atomic<std::uint64_t> sequence_restarts{0};     // accepted: time moved on, sequence went back
  std::atomic<std::uint64_t> epochs_late{0};           // older than the vehicle's newest: single-epoch solve
  std::atomic<std::uint64_t> dds_samples_rejected{0};  // refused by the DDS reader itself (its limits)
  std::atomic<std::uint64_t> fixes_store_duplicates{0};   // already stored: acknowledged with the stored fix
  std::atomic<std::uint64_t> sender_positions_capped{0};  // fixes whose status the sender policy lowered
  // Urban Trench (--trench): epochs by TrenchState (off, no-prior, no-section, applied), satellites.
  std::array<std::atomic<std::uint64_t>, 4> trench_epochs{};
  std::atomic<std::uint64_t> trench_nlos_satellites{0};     // predicted NLOS or blocked
  std::atomic<std::uint64_t> trench_dropped_satellites{0};  // not given to the estimator
  // Map-aided positioning (--roads): epochs by RoadState (off, no-prior, no-candidate, no-valid,
  // matched), as solved (before the decoder's revision); held fixes released early (vehicle quiet).
  std::array<std::atomic<std::uint64_t>, 5> road_epochs{};
  std::atomic<std::uint64_t> road_fixes_released_early{0};
  // Charging (--zones, --tariffs): records committed by evidence class (good, degraded, bridged,
  // entry), their metres and billed minor units, trips closed, fixes the charging refused.
  std::array<std::atomic<std::uint64_t>, 4> charges_stored{};
  std::atomic<std::uint64_t> charged_mm{0};  // millimetres, integer for an atomic counter
  std::atomic<std::uint64_t> charged_minor{0};
  std::atomic<std::uint64_t> charge_trips{0};
  std::atomic<std::uint64_t> charge_fixes_refused{0};  // duplicate / out of order for the charging
  LatencyHistogram queue_wait, solve, store, end_to_end;

  void reject(service::EpochRejection r) {
    epochs_rejected[static_cast<std::size_t>(r)].fetch_add(1, std::memory_order_relaxed);
  }
  std::uint64_t rejected_total() const;
};

/// Gauges read at scrape time.
struct MetricGauges {
  std::function<std::vector<std::size_t>()> queue_depths;
  std::function<std::size_t()> vehicles_tracked;
  std::function<std::size_t()> allow_list_size;  // empty = no allow-list
  std::function<store::StoreHealth()> store_health;
  std::function<std::size_t()> epoch_writers;  // writers of epochs known from discovery
};

/// Prometheus text format 0.0.4.
std::string render_prometheus(const ServerMetrics& m, const MetricGauges& g);

}  // namespace urbantoll::server
