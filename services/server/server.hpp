// The positioning server as one object: built from its configuration (store, DDS, shards,
// metrics), reloaded on SIGHUP, ticked by its owner, stopped in order, with a summary of the run.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "server/dds_context.hpp"
#include "server/ephemeris_book.hpp"
#include "server/ephemeris_subscriber.hpp"
#include "server/epoch_processor.hpp"
#include "server/epoch_subscriber.hpp"
#include "server/fix_publisher.hpp"
#include "server/metrics.hpp"
#include "server/metrics_server.hpp"
#include "server/rejection_log.hpp"
#include "server/server_config.hpp"
#include "server/shard_pool.hpp"
#include "server/vehicle_allow_list.hpp"
#include "server/writer_directory.hpp"
#include "tolling/map/road_network.hpp"
#include "server/charge_publisher.hpp"
#include "tolling/charging/charging_context.hpp"
#include "tolling/store/charge_store.hpp"
#include "tolling/store/fix_store.hpp"
#include "tolling/trench/section_index.hpp"

namespace urbantoll::server {

/// What a run did, for the summary line at exit.
struct ServerSummary {
  std::uint64_t epochs = 0, rejected = 0, without_ephemeris = 0, published = 0, stored = 0, ephemerides = 0;
  std::string rejected_by_reason;  // "duplicate=5 bad_range=2", empty when none
  std::size_t vehicles = 0;
  std::size_t uncommitted = 0;     // fixes the store still failed to commit at shutdown
  std::uint64_t charges_stored = 0, charge_trips = 0;  // --zones
  double null_sink_seconds = 0.0;  // --null-sink: first to last epoch taken
};

class Server {
 public:
  /// Validates the configuration (std::invalid_argument), reads the navigation files, opens the
  /// store (a corrupt database throws), joins DDS and starts every thread.
  explicit Server(const ServerConfig& cfg);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  /// SIGHUP: re-reads the allow-list (a file that no longer parses keeps the old list, counted).
  void reload();
  /// The owner's periodic work (every few tens of ms): ephemeris snapshot, stored-fix counter.
  void tick();
  /// Stops taking samples, drains the shards, commits what is queued (bounded), stops. Idempotent.
  ServerSummary stop();

 private:
  static std::unique_ptr<store::FixStore> open_store(const ServerConfig& cfg, ServerMetrics& metrics,
                                                     FixPublisher& publisher);
  static std::unique_ptr<store::ChargeStore> open_charge_store(const ServerConfig& cfg, ServerMetrics& metrics,
                                                               ChargePublisher* publisher);
  void start_metrics_server();
  std::size_t vehicles() const;

  // In construction order; destroyed in reverse (the store publishes through the publisher, the
  // processors read the context).
  const ServerConfig cfg_;
  ServerMetrics metrics_;
  EphemerisBook book_;
  VehicleAdmission admission_;
  std::shared_ptr<const trench::SectionIndex> sections_;  // --trench, or null
  std::shared_ptr<const map::RoadNetwork> roads_;         // --roads, or null; read-only, shared
  std::shared_ptr<const charging::ChargingContext> charging_;  // --zones, or null
  ProcessingContext ctx_;
  WriterDirectory writers_;
  DdsContext dds_;
  FixPublisher publisher_;
  std::unique_ptr<ChargePublisher> charge_publisher_;  // --zones
  std::unique_ptr<store::FixStore> store_;
  std::unique_ptr<store::ChargeStore> charges_;  // --zones; publishes through charge_publisher_
  RejectionLog rejection_log_;
  std::atomic<std::size_t> vehicles_tracked_{0};
  std::vector<std::unique_ptr<EpochProcessor>> processors_;
  std::unique_ptr<ShardPool> pool_;
  std::unique_ptr<EphemerisSubscriber> eph_subscriber_;
  std::unique_ptr<EpochSubscriber> epoch_subscriber_;
  std::unique_ptr<MetricsServer> http_;
  bool stopped_ = false;
  ServerSummary summary_;
};

}  // namespace urbantoll::server
