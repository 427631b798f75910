// What a shard worker does with one epoch: validate (service::from_dds), admission, sequence and
// time checks, solve with the vehicle's engine on the current ephemeris snapshot, publish, store.
#pragma once

#include <atomic>
#include <chrono>
#include <memory>

#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/position_engine.hpp"
#include "server/ephemeris_book.hpp"
#include "server/fix_publisher.hpp"
#include "server/metrics.hpp"
#include "server/rejection_log.hpp"
#include "server/shard_pool.hpp"
#include "server/vehicle_allow_list.hpp"
#include "server/vehicle_registry.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::server {

/// Shared by every shard.
struct ProcessingContext {
  gnss::PositionEngineOptions engine_options;
  std::shared_ptr<const gnss::IntegrityThresholds> thresholds;
  double time_window_s = 86400.0;
  double idle_timeout_s = 600.0;  // vehicles silent this long are evicted (0 = never)
  const VehicleAdmission* admission = nullptr;
  ServerMetrics* metrics = nullptr;
  EphemerisBook* ephemerides = nullptr;
  FixPublisher* publisher = nullptr;
  store::FixStore* store = nullptr;
  RejectionLog* log = nullptr;
  std::atomic<double>* newest_gps_s = nullptr;  // newest accepted epoch time, GPS seconds (0 = none)
};

class EpochProcessor {
 public:
  explicit EpochProcessor(const ProcessingContext& ctx) : ctx_(ctx) {}
  void process(EpochItem& item);
  /// Periodic work of the shard (ShardPool::Tick): evicts idle vehicles.
  void tick(std::chrono::steady_clock::time_point now);
  const VehicleRegistry& vehicles() const { return vehicles_; }

 private:
  void reject(service::EpochRejection r, const dds::GnssEpoch& s);
  bool in_time_window(double t_gps_s);

  const ProcessingContext& ctx_;
  VehicleRegistry vehicles_;
  gnss::ObsEpoch epoch_;  // reused: large fixed-capacity buffers
  std::chrono::steady_clock::time_point last_sweep_ = std::chrono::steady_clock::now();
};

}  // namespace urbantoll::server
