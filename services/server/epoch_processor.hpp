// What a shard worker does with one epoch: validate (service::from_dds), admission (allow-list,
// writer, vehicle limit), time and order checks per vehicle, solve on the current ephemeris
// snapshot, then hand the fix to the store (it is published once committed).
#pragma once

#include <atomic>
#include <chrono>
#include <memory>

#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/positioning_pipeline.hpp"
#include "server/ephemeris_book.hpp"
#include "server/fix_output.hpp"
#include "server/metrics.hpp"
#include "server/rejection_log.hpp"
#include "server/sender_positions.hpp"
#include "server/shard_pool.hpp"
#include "server/vehicle_allow_list.hpp"
#include "server/vehicle_registry.hpp"
#include "server/writer_directory.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/charging/charger.hpp"
#include "tolling/store/charge_store.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::server {

/// Shared by every shard.
struct ProcessingContext {
  gnss::PipelineOptions pipeline_options;               // checked (validate) by the caller
  const gnss::StreetSectionSource* sections = nullptr;  // Urban Trench sections (--trench), or none
  const map::RoadNetwork* roads = nullptr;              // map-aided positioning (--roads), or none
  /// Fixes held per vehicle for the decoder's revision (service::road_lag_epochs; 0 = none held).
  std::size_t road_lag = 0;
  /// A vehicle silent this long has its held fixes released with the decisions made so far.
  double held_release_s = 5.0;
  std::shared_ptr<const gnss::IntegrityThresholds> thresholds;
  /// Epoch times later than the server clock plus this, or jumping ahead of their vehicle's last
  /// epoch by more than the server time elapsed plus this, are refused.
  double time_window_s = 86400.0;
  double idle_timeout_s = 600.0;        // vehicles silent this long are evicted (0 = never)
  std::size_t max_vehicles = 200000;    // new vehicles beyond this are refused (vehicle_limit)
  bool secure = false;                  // DDS Security on: a writer must name the vehicle in its partitions
  bool trust_sender_positions = false;  // unverifiable sender-supplied satellite positions not capped
  const VehicleAdmission* admission = nullptr;
  const WriterDirectory* writers = nullptr;
  ServerMetrics* metrics = nullptr;
  EphemerisBook* ephemerides = nullptr;
  FixOutput* publisher = nullptr;
  store::FixStore* store = nullptr;
  /// Charging (--zones, --tariffs): each shard charges its vehicles' final fixes; the records go to
  /// `charges` (which publishes them once committed). Null = no charging.
  std::shared_ptr<const charging::ChargingContext> charging;
  store::ChargeStore* charges = nullptr;
  RejectionLog* log = nullptr;
  std::atomic<std::size_t>* vehicles_tracked = nullptr;  // over all shards
};

class EpochProcessor {
 public:
  explicit EpochProcessor(const ProcessingContext& ctx);
  void process(EpochItem& item);
  /// Periodic work of the shard (ShardPool::Tick): releases quiet vehicles' held fixes, evicts
  /// idle vehicles.
  void tick(std::chrono::steady_clock::time_point now);
  /// Releases every vehicle's held fixes (at shutdown, once the workers stopped).
  void release_all_held();
  /// Closes every open trip and hands its charges to the store (at shutdown, after
  /// release_all_held: a server stop ends the trips; the next fix starts a new one).
  void close_all_trips();
  const VehicleRegistry& vehicles() const { return vehicles_; }

 private:
  /// How an epoch stands against its vehicle's history.
  enum class Order { First, Newer, Late };

  void reject(service::EpochRejection r, const dds::GnssEpoch& s);
  service::EpochRejection check_time() const;
  service::EpochRejection check_writer(const EpochItem& item, const std::string& id, VehicleState* v) const;
  service::EpochRejection check_order(const VehicleState* v, std::uint64_t seq,
                                      std::chrono::steady_clock::time_point now, Order& order) const;
  VehicleState& admit(const std::string& id, VehicleState* v, const EpochItem& item, Order order);
  gnss::Fix solve(VehicleState& v, Order order, const gnss::NavStore& nav);
  void store(const std::string& id, const HeldFixTag& tag, VehicleState& v, const gnss::Fix& fix);
  void hold_or_store(const std::string& id, const HeldFixTag& tag, VehicleState& v, gnss::Fix fix,
                     Order order);
  void release_held(const std::string& id, VehicleState& v);
  void release_quiet(std::chrono::steady_clock::time_point now);
  void charge(const std::string& id, const HeldFixTag& tag, const gnss::Fix& fix);
  void close_silent_trips(std::chrono::steady_clock::time_point now);
  void emit_charges();

  const ProcessingContext& ctx_;
  VehicleRegistry vehicles_;
  gnss::ObsEpoch epoch_;  // reused: large fixed-capacity buffers
  std::chrono::steady_clock::time_point last_sweep_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_release_ = std::chrono::steady_clock::now();
  std::chrono::steady_clock::time_point last_trip_check_ = std::chrono::steady_clock::now();
  std::unique_ptr<charging::Charger> charger_;  // --zones: this shard's vehicles
  charging::ChargeOutput charge_out_;           // scratch: records and trips of one call
};

}  // namespace urbantoll::server
