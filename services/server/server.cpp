#include "server/server.hpp"

#include <spdlog/spdlog.h>

#include <cmath>
#include <stdexcept>

#include "common/charging_settings.hpp"
#include "common/revised_fixes.hpp"
#include "common/road_map.hpp"
#include "common/trench_sections.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "server/fix_record.hpp"
#include "tolling/store/pg_charge_store.hpp"
#include "tolling/store/pg_fix_store.hpp"
#include "tolling/store/sqlite_charge_store.hpp"
#include "tolling/store/sqlite_fix_store.hpp"
#include "tolling/store/store_url.hpp"

namespace urbantoll::server {
namespace {

/// How long stop() waits for the store to commit what is queued before it gives up (the run then
/// exits non-zero): long enough for a slow disk, short enough for a service manager's stop timeout.
constexpr std::chrono::milliseconds kShutdownFlush{10000};

double wall_clock_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string unhealthy_reason(const store::FixStore& s) {
  const store::StoreHealth h = s.health();
  if (h.healthy) return {};
  return "store: " + h.last_error + " (" + std::to_string(h.queued) + " fixes waiting, " +
         std::to_string(h.commit_failures) + " failed commits)";
}

const ServerConfig& validated(const ServerConfig& cfg) {
  validate(cfg);
  return cfg;
}

gnss::NavStore read_nav_files(const std::vector<std::string>& files, ServerMetrics& metrics) {
  gnss::NavStore nav;
  for (const auto& f : files) {
    const auto summary = gnss::read_rinex_nav(f, nav);
    metrics.ephemerides.fetch_add(summary.kepler_records + summary.glonass_records);
    spdlog::info("nav {}: {} Kepler, {} GLONASS records", f, summary.kepler_records, summary.glonass_records);
  }
  return nav;
}

DdsContextOptions dds_options(const ServerConfig& cfg, WriterDirectory& writers) {
  DdsContextOptions o;
  o.domain = cfg.domain;
  o.profile_file = cfg.profile;
  o.security = service::SecurityOptions{cfg.security_dir, cfg.identity};
  o.interfaces = cfg.interfaces;
  o.max_vehicles = cfg.max_vehicles;
  o.listener = &writers;
  o.charges = cfg.charging.enabled();
  return o;
}

/// The charging of --zones / --tariffs over the road network, once for every shard.
std::shared_ptr<const charging::ChargingContext> load_charging(
    const ServerConfig& cfg, std::shared_ptr<const map::RoadNetwork> roads) {
  if (!cfg.charging.enabled()) return nullptr;
  std::string summary;
  std::vector<std::string> warnings;
  auto context =
      service::load_charging(cfg.charging, std::move(roads), cfg.positioning.roads, &summary, &warnings);
  spdlog::info("serve: charging: {}; degraded {}, bridged {}, trip silence {} s", summary,
               cfg.charging.degraded, cfg.charging.bridged, cfg.charging.trip_silence_s);
  for (const auto& w : warnings) spdlog::warn("serve: charging: {}", w);
  return context;
}

std::shared_ptr<const trench::SectionIndex> load_sections(const ServerConfig& cfg) {
  if (cfg.positioning.trench.empty()) return nullptr;
  std::string summary;
  auto index = service::load_trench_sections(cfg.positioning.trench, &summary);
  spdlog::info("serve: Urban Trench: {}, NLOS policy {}", summary, cfg.positioning.nlos);
  return index;
}

/// The road network of --roads (with the trench sections, if any), once for every shard.
std::shared_ptr<const map::RoadNetwork> load_roads(const ServerConfig& cfg,
                                                   std::shared_ptr<const trench::SectionIndex> sections) {
  if (cfg.positioning.roads.empty()) return nullptr;
  std::string summary;
  auto roads = service::load_road_network(cfg.positioning.roads, std::move(sections), &summary);
  spdlog::info("serve: roads: {}, selection {}, lag {} epochs", summary, cfg.positioning.road_selection,
               cfg.positioning.road_lag);
  return roads;
}

ProcessingContext processing_context(const ServerConfig& cfg) {
  ProcessingContext ctx;
  ctx.pipeline_options = service::to_pipeline_options(cfg.positioning);  // checked
  ctx.thresholds = std::make_shared<const gnss::IntegrityThresholds>(ctx.pipeline_options.p_false_alarm,
                                                                     ctx.pipeline_options.p_missed_detection);
  ctx.time_window_s = cfg.time_window_s;
  ctx.idle_timeout_s = cfg.idle_timeout_s;
  ctx.max_vehicles = cfg.max_vehicles;
  ctx.secure = !cfg.security_dir.empty();
  ctx.trust_sender_positions = cfg.sender_positions == "trust";
  return ctx;
}

}  // namespace

std::unique_ptr<store::FixStore> Server::open_store(const ServerConfig& cfg, ServerMetrics& metrics,
                                                    FixPublisher& publisher) {
  store::WriterOptions<store::FixRecord> so;
  so.max_commit_delay = std::chrono::milliseconds(std::llround(cfg.commit_delay_s * 1000.0));
  so.give_up_after = std::chrono::milliseconds(1000);  // after kShutdownFlush already waited
  // A fix is published once its row is committed: a fix a vehicle receives is stored.
  so.on_committed = [&metrics, &publisher](const store::FixRecord& r, bool inserted, double wait_s) {
    metrics.store.observe(wait_s);
    if (!inserted) metrics.fixes_store_duplicates.fetch_add(1, std::memory_order_relaxed);
    dds::PositionFix out;
    to_dds(r, out);
    publisher.publish(out);
    if (r.epoch_sent_time_s > 0) metrics.end_to_end.observe(wall_clock_s() - r.epoch_sent_time_s);
  };
  so.on_error = [](const std::string& message) { spdlog::error("store: {}", message); };
  const std::string shown = store::redact_db_url(cfg.db);
  store::StoreSummary at_open;
  std::unique_ptr<store::FixStore> s;
  if (store::engine_of(cfg.db) == store::Engine::Postgres) {
    auto pg = std::make_unique<store::PgFixStore>(cfg.db, std::move(so));
    at_open = pg->summary_at_open();
    s = std::move(pg);
  } else {
    store::SqliteFixStoreOptions lite;
    static_cast<store::WriterOptions<store::FixRecord>&>(lite) = std::move(so);
    auto sq = std::make_unique<store::SqliteFixStore>(cfg.db, std::move(lite));
    at_open = sq->summary_at_open();
    s = std::move(sq);
  }
  spdlog::info("store {}: {} fixes of {} vehicles stored before this start", shown, at_open.rows,
               at_open.vehicles);
  return s;
}

std::unique_ptr<store::ChargeStore> Server::open_charge_store(const ServerConfig& cfg, ServerMetrics& metrics,
                                                              ChargePublisher* publisher) {
  if (!publisher) return nullptr;
  store::ChargeStoreOptions co;
  co.max_commit_delay = std::chrono::milliseconds(std::llround(cfg.commit_delay_s * 1000.0));
  co.give_up_after = std::chrono::milliseconds(1000);
  // A charge is published once committed, with its place in the vehicle's hash chain.
  co.on_committed = [&metrics, publisher](const charging::ChargeRecord& r, bool inserted, double) {
    if (!inserted) return;  // a re-charged stretch already stored and published
    metrics.charges_stored[static_cast<std::size_t>(r.evidence)].fetch_add(1, std::memory_order_relaxed);
    metrics.charged_mm.fetch_add(static_cast<std::uint64_t>(std::llround(r.distance_m * 1000.0)),
                                 std::memory_order_relaxed);
    if (r.status != charging::ChargeStatus::Held && r.amount_minor > 0)
      metrics.charged_minor.fetch_add(static_cast<std::uint64_t>(r.amount_minor), std::memory_order_relaxed);
    publisher->publish(r);
  };
  co.on_error = [](const std::string& message) { spdlog::error("charge store: {}", message); };
  if (store::engine_of(cfg.db) == store::Engine::Postgres)
    return std::make_unique<store::PgChargeStore>(cfg.db, std::move(co));
  return std::make_unique<store::SqliteChargeStore>(cfg.db, std::move(co));
}

Server::Server(const ServerConfig& cfg)
    : cfg_(validated(cfg)),
      book_(read_nav_files(cfg.nav, metrics_)),
      admission_(cfg.allow_list),
      sections_(load_sections(cfg)),
      roads_(load_roads(cfg, sections_)),
      charging_(load_charging(cfg, roads_)),
      ctx_(processing_context(cfg)),
      writers_(kEpochTopic),
      dds_(dds_options(cfg, writers_)),
      publisher_(dds_.fix_writer(), metrics_),
      charge_publisher_(charging_ ? std::make_unique<ChargePublisher>(dds_.charge_writer()) : nullptr),
      store_(open_store(cfg, metrics_, publisher_)),
      charges_(open_charge_store(cfg, metrics_, charge_publisher_.get())) {
  if (admission_.enabled())
    spdlog::info("serve: allow-list {}: {} vehicles admitted", cfg.allow_list, admission_.size());
  ctx_.sections = sections_.get();
  // --map-aid off: the roads are the charging's map only; the positioning works without them.
  ctx_.roads = cfg.positioning.map_aided(charging_ != nullptr) ? roads_.get() : nullptr;
  ctx_.road_lag = service::road_lag_epochs(ctx_.pipeline_options, ctx_.roads != nullptr);
  ctx_.admission = &admission_;
  ctx_.writers = &writers_;
  ctx_.metrics = &metrics_;
  ctx_.ephemerides = &book_;
  ctx_.publisher = &publisher_;
  ctx_.store = store_.get();
  ctx_.charging = charging_;
  ctx_.charges = charges_.get();
  ctx_.log = &rejection_log_;
  ctx_.vehicles_tracked = &vehicles_tracked_;
  std::vector<ShardPool::Handler> handlers;
  std::vector<ShardPool::Tick> ticks;
  for (int i = 0; i < cfg.workers; ++i) {
    EpochProcessor* p = processors_.emplace_back(std::make_unique<EpochProcessor>(ctx_)).get();
    handlers.emplace_back([p](EpochItem& item) { p->process(item); });
    ticks.emplace_back([p](std::chrono::steady_clock::time_point now) { p->tick(now); });
  }
  pool_ = std::make_unique<ShardPool>(std::move(handlers), cfg.queue_capacity, std::move(ticks));
  eph_subscriber_ = std::make_unique<EphemerisSubscriber>(dds_.ephemeris_reader(), dds_.ionosphere_reader(),
                                                          book_, metrics_);
  epoch_subscriber_ =
      std::make_unique<EpochSubscriber>(dds_.epoch_reader(), *pool_, metrics_, cfg.null_sink, &writers_);
  if (cfg.null_sink) spdlog::warn("serve: --null-sink: epochs are only counted (no fixes, no store)");
  start_metrics_server();
  spdlog::info(
      "serve: domain {}, {} workers, mode {}, store {}, metrics {}, QoS {}", cfg.domain, cfg.workers,
      cfg.positioning.mode, cfg.db,
      cfg.metrics_port > 0 ? "http://127.0.0.1:" + std::to_string(cfg.metrics_port) + "/metrics" : "off",
      cfg.profile.empty() ? "built-in" : cfg.profile);
}

Server::~Server() { stop(); }

void Server::start_metrics_server() {
  if (cfg_.metrics_port <= 0) return;
  MetricGauges gauges;
  gauges.queue_depths = [this] { return pool_->depths(); };
  gauges.vehicles_tracked = [this] { return vehicles(); };
  if (admission_.enabled()) gauges.allow_list_size = [this] { return admission_.size(); };
  gauges.store_health = [this] { return store_->health(); };
  gauges.epoch_writers = [this] { return writers_.size(); };
  http_ = std::make_unique<MetricsServer>(
      cfg_.metrics_port, [this, gauges] { return render_prometheus(metrics_, gauges); },
      [this] { return unhealthy_reason(*store_); });
}

std::size_t Server::vehicles() const {
  std::size_t n = 0;
  for (const auto& p : processors_) n += p->vehicles().size();
  return n;
}

void Server::reload() {
  if (!admission_.enabled()) {
    spdlog::info("serve: SIGHUP: no allow-list configured, nothing to reload");
    return;
  }
  try {
    const std::size_t n = admission_.reload();
    metrics_.allow_list_reloads.fetch_add(1);
    spdlog::info("serve: SIGHUP: allow-list {} reloaded, {} vehicles", cfg_.allow_list, n);
  } catch (const std::exception& e) {
    metrics_.allow_list_reload_errors.fetch_add(1);
    spdlog::error("serve: SIGHUP: {} (the previous allow-list stays in force)", e.what());
  }
}

void Server::tick() {
  book_.publish_if_due();
  metrics_.fixes_stored.store(store_->stored());
}

ServerSummary Server::stop() {
  if (stopped_) return summary_;
  stopped_ = true;
  epoch_subscriber_->stop();
  eph_subscriber_->stop();
  pool_->drain_and_stop();
  // The workers are gone: their vehicles' held fixes go to the store from here.
  for (const auto& p : processors_) p->release_all_held();
  for (const auto& p : processors_) p->close_all_trips();
  if (charges_ && !charges_->flush(kShutdownFlush))
    spdlog::error("serve: the store did not commit every charge within {} s; giving up on the rest",
                  std::chrono::duration<double>(kShutdownFlush).count());
  if (!store_->flush(kShutdownFlush))
    spdlog::error("serve: the store did not commit every fix within {} s ({}); giving up on the rest",
                  std::chrono::duration<double>(kShutdownFlush).count(), unhealthy_reason(*store_));
  http_.reset();  // no scrape may read the store once it is gone
  ServerSummary& s = summary_;
  s.stored = store_->stored();
  s.uncommitted = store_->health().queued;
  if (charges_) s.charges_stored = charges_->stored();
  s.charge_trips = metrics_.charge_trips.load();
  charges_.reset();
  store_.reset();  // stops the writer (rows still failing are given up and counted)
  metrics_.fixes_stored.store(s.stored);
  for (int r = 1; r < kRejectionReasons; ++r) {
    const auto n = metrics_.epochs_rejected[static_cast<std::size_t>(r)].load();
    if (n == 0) continue;
    if (!s.rejected_by_reason.empty()) s.rejected_by_reason += ' ';
    s.rejected_by_reason +=
        std::string(service::to_string(static_cast<service::EpochRejection>(r))) + "=" + std::to_string(n);
  }
  s.epochs = metrics_.epochs_received.load();
  s.rejected = metrics_.rejected_total();
  s.without_ephemeris = metrics_.epochs_without_ephemeris.load();
  s.published = metrics_.fixes_published.load();
  s.ephemerides = metrics_.ephemerides.load();
  s.vehicles = vehicles();
  s.null_sink_seconds = epoch_subscriber_->active_seconds();
  return s;
}

}  // namespace urbantoll::server
