// `urbantoll serve`: the DDS positioning server (issue 3). Parses the options, wires the parts
// (services/server/*) together, waits for SIGINT / SIGTERM (sigtimedwait on the main thread,
// the signals blocked in every thread) or --duration, reloads the allow-list on SIGHUP, then
// shuts down in order: stop taking samples, drain the shard queues, flush the store, summary.
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "gnss/rinex/nav_reader.hpp"
#include "server/dds_context.hpp"
#include "server/ephemeris_book.hpp"
#include "server/ephemeris_subscriber.hpp"
#include "server/epoch_processor.hpp"
#include "server/epoch_subscriber.hpp"
#include "server/fix_publisher.hpp"
#include "server/fix_record.hpp"
#include "server/metrics.hpp"
#include "server/metrics_server.hpp"
#include "server/rejection_log.hpp"
#include "server/server_config.hpp"
#include "server/shard_pool.hpp"
#include "server/vehicle_allow_list.hpp"
#include "server/writer_directory.hpp"
#include "tolling/store/sqlite_fix_store.hpp"

namespace urbantoll::cli {
namespace {

double wall_clock_s() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

using server::ServerConfig;

/// Blocks SIGINT, SIGTERM and SIGHUP in this thread and every thread started after it; restores.
class BlockedSignals {
 public:
  BlockedSignals() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    sigaddset(&set_, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set_, &old_);
  }
  ~BlockedSignals() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  BlockedSignals(const BlockedSignals&) = delete;
  BlockedSignals& operator=(const BlockedSignals&) = delete;
  /// The signal received within `timeout`, or 0.
  int wait_for(std::chrono::milliseconds timeout) const {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1000);
    ts.tv_nsec = static_cast<long>((timeout.count() % 1000) * 1000000);
    const int s = sigtimedwait(&set_, nullptr, &ts);
    return s > 0 ? s : 0;
  }

 private:
  sigset_t set_{}, old_{};
};

/// How long shutdown waits for the store to commit what is queued before it gives up (and exits
/// non-zero): long enough for a slow disk, short enough for a service manager's stop timeout.
constexpr std::chrono::milliseconds kShutdownFlush{10000};

std::string unhealthy_reason(const store::FixStore& s) {
  const store::StoreHealth h = s.health();
  if (h.healthy) return {};
  return "store: " + h.last_error + " (" + std::to_string(h.queued) + " fixes waiting, " +
         std::to_string(h.commit_failures) + " failed commits)";
}

/// Opens the store (a corrupt database stops the server here) and wires its commit callback:
/// a fix is published once its row is committed, so a fix a vehicle receives is stored.
std::unique_ptr<store::SqliteFixStore> open_store(const ServerConfig& cfg, server::ServerMetrics& metrics,
                                                  server::FixPublisher& publisher) {
  store::SqliteFixStoreOptions so;
  so.max_commit_delay = std::chrono::milliseconds(std::llround(cfg.commit_delay_s * 1000.0));
  so.give_up_after = std::chrono::milliseconds(1000);  // after kShutdownFlush already waited
  so.on_committed = [&metrics, &publisher](const store::FixRecord& r, bool inserted, double wait_s) {
    metrics.store.observe(wait_s);
    if (!inserted) metrics.fixes_store_duplicates.fetch_add(1, std::memory_order_relaxed);
    dds::PositionFix out;
    server::to_dds(r, out);
    publisher.publish(out);
    if (r.epoch_sent_time_s > 0) metrics.end_to_end.observe(wall_clock_s() - r.epoch_sent_time_s);
  };
  so.on_error = [](const std::string& message) { spdlog::error("store: {}", message); };
  auto s = std::make_unique<store::SqliteFixStore>(cfg.db, std::move(so));
  const store::StoreSummary& at_open = s->summary_at_open();
  spdlog::info("store {}: {} fixes of {} vehicles stored before this start", cfg.db, at_open.rows,
               at_open.vehicles);
  return s;
}

int run_serve(const ServerConfig& cfg) {
  server::validate(cfg);
  // Logs on stderr: stdout carries only the summary line.
  if (!spdlog::get("serve")) spdlog::set_default_logger(spdlog::stderr_color_mt("serve"));
  const BlockedSignals signals;  // before any thread exists
  const auto t0 = std::chrono::steady_clock::now();

  server::ServerMetrics metrics;
  gnss::NavStore nav;
  for (const auto& f : cfg.nav) {
    const auto summary = gnss::read_rinex_nav(f, nav);
    metrics.ephemerides.fetch_add(summary.kepler_records + summary.glonass_records);
    spdlog::info("nav {}: {} Kepler, {} GLONASS records", f, summary.kepler_records, summary.glonass_records);
  }
  server::EphemerisBook book(std::move(nav));

  gnss::PipelineOptions pipeline_options;
  pipeline_options.mode = gnss::solve_mode_from_string(cfg.mode);
  if (const std::string why = pipeline_options.validate(); !why.empty()) throw std::invalid_argument(why);
  server::ProcessingContext ctx;
  ctx.pipeline_options = pipeline_options;
  ctx.thresholds = std::make_shared<const gnss::IntegrityThresholds>(pipeline_options.p_false_alarm,
                                                                     pipeline_options.p_missed_detection);
  ctx.time_window_s = cfg.time_window_s;
  ctx.idle_timeout_s = cfg.idle_timeout_s;
  ctx.max_vehicles = cfg.max_vehicles;
  ctx.secure = !cfg.security_dir.empty();
  ctx.trust_sender_positions = cfg.sender_positions == "trust";
  server::VehicleAdmission admission(cfg.allow_list);
  if (admission.enabled())
    spdlog::info("serve: allow-list {}: {} vehicles admitted", cfg.allow_list, admission.size());
  ctx.admission = &admission;

  // DDS first, the store after it: the store publishes each fix once committed, so the publisher
  // must outlive the store (destroyed in reverse order).
  server::WriterDirectory writers(server::kEpochTopic);
  server::DdsContextOptions dds_options;
  dds_options.domain = cfg.domain;
  dds_options.profile_file = cfg.profile;
  dds_options.security = service::SecurityOptions{cfg.security_dir, cfg.identity};
  dds_options.interfaces = cfg.interfaces;
  dds_options.max_vehicles = cfg.max_vehicles;
  dds_options.listener = &writers;
  server::DdsContext dds(dds_options);
  server::FixPublisher publisher(dds.fix_writer(), metrics);
  std::unique_ptr<store::SqliteFixStore> fix_store = open_store(cfg, metrics, publisher);

  server::RejectionLog rejection_log;
  std::atomic<std::size_t> vehicles_tracked{0};
  ctx.writers = &writers;
  ctx.metrics = &metrics;
  ctx.ephemerides = &book;
  ctx.publisher = &publisher;
  ctx.store = fix_store.get();
  ctx.log = &rejection_log;
  ctx.vehicles_tracked = &vehicles_tracked;

  std::vector<std::unique_ptr<server::EpochProcessor>> processors;
  std::vector<server::ShardPool::Handler> handlers;
  std::vector<server::ShardPool::Tick> ticks;
  for (int i = 0; i < cfg.workers; ++i) {
    processors.push_back(std::make_unique<server::EpochProcessor>(ctx));
    handlers.emplace_back([p = processors.back().get()](server::EpochItem& item) { p->process(item); });
    ticks.emplace_back(
        [p = processors.back().get()](std::chrono::steady_clock::time_point now) { p->tick(now); });
  }
  auto vehicles = [&processors] {
    std::size_t n = 0;
    for (const auto& p : processors) n += p->vehicles().size();
    return n;
  };
  server::ShardPool pool(std::move(handlers), cfg.queue_capacity, std::move(ticks));
  server::EphemerisSubscriber eph_subscriber(dds.ephemeris_reader(), dds.ionosphere_reader(), book, metrics);
  server::EpochSubscriber epoch_subscriber(dds.epoch_reader(), pool, metrics, cfg.null_sink);
  if (cfg.null_sink) spdlog::warn("serve: --null-sink: epochs are only counted (no fixes, no store)");

  std::unique_ptr<server::MetricsServer> http;
  if (cfg.metrics_port > 0) {
    server::MetricGauges gauges;
    gauges.queue_depths = [&pool] { return pool.depths(); };
    gauges.vehicles_tracked = vehicles;
    if (admission.enabled()) gauges.allow_list_size = [&admission] { return admission.size(); };
    gauges.store_health = [&fix_store] { return fix_store->health(); };
    gauges.epoch_writers = [&writers] { return writers.size(); };
    http = std::make_unique<server::MetricsServer>(
        cfg.metrics_port, [&metrics, gauges] { return server::render_prometheus(metrics, gauges); },
        [&fix_store] { return unhealthy_reason(*fix_store); });
  }
  spdlog::info(
      "serve: domain {}, {} workers, mode {}, store {}, metrics {}, QoS {}", cfg.domain, cfg.workers,
      cfg.mode, cfg.db,
      cfg.metrics_port > 0 ? "http://127.0.0.1:" + std::to_string(cfg.metrics_port) + "/metrics" : "off",
      cfg.profile.empty() ? "built-in" : cfg.profile);

  const char* why = "duration elapsed";
  for (;;) {
    if (const int sig = signals.wait_for(std::chrono::milliseconds(20)); sig == SIGHUP) {
      if (!admission.enabled()) {
        spdlog::info("serve: SIGHUP: no allow-list configured, nothing to reload");
      } else {
        try {
          const std::size_t n = admission.reload();
          metrics.allow_list_reloads.fetch_add(1);
          spdlog::info("serve: SIGHUP: allow-list {} reloaded, {} vehicles", cfg.allow_list, n);
        } catch (const std::exception& e) {
          metrics.allow_list_reload_errors.fetch_add(1);
          spdlog::error("serve: SIGHUP: {} (the previous allow-list stays in force)", e.what());
        }
      }
    } else if (sig != 0) {
      why = sig == SIGINT ? "SIGINT" : "SIGTERM";
      break;
    }
    book.publish_if_due();
    metrics.fixes_stored.store(fix_store->stored());
    if (cfg.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= cfg.duration_s)
      break;
  }
  spdlog::info("serve: stopping ({})", why);
  epoch_subscriber.stop();
  eph_subscriber.stop();
  pool.drain_and_stop();
  const bool flushed = fix_store->flush(kShutdownFlush);
  if (!flushed)
    spdlog::error("serve: the store did not commit every fix within {} s ({}); giving up on the rest",
                  std::chrono::duration<double>(kShutdownFlush).count(), unhealthy_reason(*fix_store));
  http.reset();  // no scrape may read the store once it is gone
  const std::uint64_t stored_at_close = fix_store->stored();
  const std::size_t uncommitted = fix_store->health().queued;
  fix_store.reset();  // stops the writer (rows still failing are given up and counted)
  metrics.fixes_stored.store(stored_at_close);

  std::string rejected;
  for (int r = 1; r < server::kRejectionReasons; ++r) {
    const auto n = metrics.epochs_rejected[static_cast<std::size_t>(r)].load();
    if (n > 0)
      rejected += std::string(rejected.empty() ? "" : " ") +
                  service::to_string(static_cast<service::EpochRejection>(r)) + "=" + std::to_string(n);
  }
  std::printf(
      "serve: epochs %llu, rejected %llu%s%s%s, no ephemeris %llu, fixes published %llu, stored %llu, "
      "vehicles "
      "%zu, ephemerides %llu\n",
      static_cast<unsigned long long>(metrics.epochs_received.load()),
      static_cast<unsigned long long>(metrics.rejected_total()), rejected.empty() ? "" : " (",
      rejected.c_str(), rejected.empty() ? "" : ")",
      static_cast<unsigned long long>(metrics.epochs_without_ephemeris.load()),
      static_cast<unsigned long long>(metrics.fixes_published.load()),
      static_cast<unsigned long long>(metrics.fixes_stored.load()), vehicles(),
      static_cast<unsigned long long>(metrics.ephemerides.load()));
  if (uncommitted > 0)
    std::printf(
        "serve: %zu fixes were not committed (store failing at shutdown); their vehicles re-send them\n",
        uncommitted);
  if (cfg.null_sink) {
    const double s = epoch_subscriber.active_seconds();
    std::printf("null-sink: epochs %llu, first to last %.3f s, %.1f epochs/s\n",
                static_cast<unsigned long long>(metrics.epochs_received.load()), s,
                s > 0 ? static_cast<double>(metrics.epochs_received.load()) / s : 0.0);
  }
  std::fflush(stdout);
  return uncommitted > 0 ? 3 : 0;
}

}  // namespace

std::function<int()> add_serve_command(CLI::App& app) {
  struct Parsed {
    ServerConfig flags;
    std::string config;
    std::string nav;
    CLI::Option *domain, *db, *workers, *metrics_port, *nav_opt, *mode, *profile, *duration, *allow_list,
        *idle_timeout, *security, *identity, *interfaces, *max_vehicles, *sender_positions, *commit_delay;
  };
  auto p = std::make_shared<Parsed>();
  CLI::App* s = app.add_subcommand("serve", "Run the DDS positioning server");
  ServerConfig& f = p->flags;
  s->add_option("--config", p->config, "JSON configuration file (keys as the flags); flags override it")
      ->check(CLI::ExistingFile);
  p->domain = s->add_option("--domain", f.domain, "DDS domain id")->capture_default_str();
  p->db = s->add_option("--db", f.db, "SQLite fix store")->capture_default_str();
  p->workers = s->add_option("--workers", f.workers, "Worker threads (vehicles are sharded over them)")
                   ->capture_default_str();
  p->metrics_port =
      s->add_option("--metrics-port", f.metrics_port, "Prometheus /metrics port on 127.0.0.1, 0 = off")
          ->capture_default_str();
  p->nav_opt = s->add_option("--nav", p->nav, "Navigation file(s), comma-separated, read at start");
  p->mode = s->add_option("--mode", f.mode, "spp | raim | robust | track")->capture_default_str();
  p->profile =
      s->add_option("--profile", f.profile, "Fast DDS XML profiles file (e.g. deploy/dds/profiles.xml)");
  p->duration =
      s->add_option("--duration", f.duration_s, "Stop after this many seconds (0 = until SIGINT/SIGTERM)")
          ->capture_default_str();
  p->allow_list =
      s->add_option("--allow-list", f.allow_list,
                    "File of admitted vehicle ids (one per line, # comments); reloaded on SIGHUP");
  p->idle_timeout =
      s->add_option("--idle-timeout", f.idle_timeout_s, "Evict vehicles silent this many seconds (0 = never)")
          ->capture_default_str();
  p->max_vehicles =
      s->add_option("--max-vehicles", f.max_vehicles, "Vehicles tracked at most; new ones beyond are refused")
          ->capture_default_str();
  p->sender_positions = s->add_option("--sender-positions", f.sender_positions,
                                      "Satellite positions sent with epochs: verify (against broadcast "
                                      "ephemerides; unverifiable caps the fix at unchecked) | trust")
                            ->capture_default_str();
  p->commit_delay =
      s->add_option("--commit-delay", f.commit_delay_s, "Seconds within which a fix is committed (<= 1)")
          ->capture_default_str();
  p->interfaces = s->add_option("--interfaces", f.interfaces,
                                "DDS network interfaces: addresses, comma-separated (docs/security.md)");
  p->security =
      s->add_option("--security", f.security_dir,
                    "DDS Security: folder of deploy/security/make-certs.sh (CA, governance, certificates)");
  p->identity = s->add_option("--identity", f.identity, "With --security: the certificate to use")
                    ->capture_default_str();
  // Hidden (bench/e2e_throughput.sh): same reader and QoS, epochs only counted.
  s->add_flag("--null-sink", p->flags.null_sink, "")->group("");
  return [p] {
    ServerConfig cfg;
    if (!p->config.empty()) server::load_json_config(p->config, cfg);
    const ServerConfig& given = p->flags;
    if (p->domain->count()) cfg.domain = given.domain;
    if (p->db->count()) cfg.db = given.db;
    if (p->workers->count()) cfg.workers = given.workers;
    if (p->metrics_port->count()) cfg.metrics_port = given.metrics_port;
    if (p->nav_opt->count()) cfg.nav = server::split_commas(p->nav);
    if (p->mode->count()) cfg.mode = given.mode;
    if (p->profile->count()) cfg.profile = given.profile;
    if (p->duration->count()) cfg.duration_s = given.duration_s;
    if (p->allow_list->count()) cfg.allow_list = given.allow_list;
    if (p->idle_timeout->count()) cfg.idle_timeout_s = given.idle_timeout_s;
    if (p->interfaces->count()) cfg.interfaces = given.interfaces;
    if (p->max_vehicles->count()) cfg.max_vehicles = given.max_vehicles;
    if (p->sender_positions->count()) cfg.sender_positions = given.sender_positions;
    if (p->commit_delay->count()) cfg.commit_delay_s = given.commit_delay_s;
    if (p->security->count()) cfg.security_dir = given.security_dir;
    if (p->identity->count()) cfg.identity = given.identity;
    cfg.null_sink = given.null_sink;
    return run_serve(cfg);
  };
}

}  // namespace urbantoll::cli
