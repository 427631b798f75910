// `urbantoll serve`: the DDS positioning server (docs/server.md). Parses the options (one table,
// server_config), builds a server::Server, waits for SIGINT / SIGTERM (sigtimedwait on the main
// thread, the signals blocked in every thread) or --duration, reloads the allow-list on SIGHUP,
// then stops the server and prints its summary.
#include <signal.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "server/server.hpp"
#include "server/server_config.hpp"

namespace urbantoll::cli {
namespace {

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

void print_summary(const server::ServerSummary& s, bool null_sink) {
  const bool any = !s.rejected_by_reason.empty();
  std::printf(
      "serve: epochs %llu, rejected %llu%s%s%s, no ephemeris %llu, fixes published %llu, stored %llu, "
      "vehicles %zu, ephemerides %llu\n",
      static_cast<unsigned long long>(s.epochs), static_cast<unsigned long long>(s.rejected), any ? " (" : "",
      s.rejected_by_reason.c_str(), any ? ")" : "", static_cast<unsigned long long>(s.without_ephemeris),
      static_cast<unsigned long long>(s.published), static_cast<unsigned long long>(s.stored), s.vehicles,
      static_cast<unsigned long long>(s.ephemerides));
  if (s.charge_trips > 0 || s.charges_stored > 0)
    std::printf("serve: charges stored %llu, trips closed %llu\n", static_cast<unsigned long long>(s.charges_stored),
                static_cast<unsigned long long>(s.charge_trips));
  if (s.uncommitted > 0)
    std::printf(
        "serve: %zu fixes were not committed (store failing at shutdown); their vehicles re-send them\n",
        s.uncommitted);
  if (null_sink)
    std::printf("null-sink: epochs %llu, first to last %.3f s, %.1f epochs/s\n",
                static_cast<unsigned long long>(s.epochs), s.null_sink_seconds,
                s.null_sink_seconds > 0 ? static_cast<double>(s.epochs) / s.null_sink_seconds : 0.0);
  std::fflush(stdout);
}

int run_serve(const ServerConfig& cfg) {
  server::validate(cfg);
  // Logs on stderr: stdout carries only the summary line.
  if (!spdlog::get("serve")) spdlog::set_default_logger(spdlog::stderr_color_mt("serve"));
  const BlockedSignals signals;  // before any thread exists
  const auto t0 = std::chrono::steady_clock::now();
  server::Server srv(cfg);
  const char* why = "duration elapsed";
  for (;;) {
    const int sig = signals.wait_for(std::chrono::milliseconds(20));
    if (sig == SIGHUP) {
      srv.reload();
    } else if (sig != 0) {
      why = sig == SIGINT ? "SIGINT" : "SIGTERM";
      break;
    }
    srv.tick();
    if (cfg.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= cfg.duration_s)
      break;
  }
  spdlog::info("serve: stopping ({})", why);
  const server::ServerSummary summary = srv.stop();
  print_summary(summary, cfg.null_sink);
  return summary.uncommitted > 0 ? 3 : 0;
}

}  // namespace

std::function<int()> add_serve_command(CLI::App& app) {
  struct Parsed {
    ServerConfig flags;
    std::string config;
    std::vector<service::Option<ServerConfig>> table = server::config_options();
    std::unique_ptr<service::BoundFlags<ServerConfig>> bound;
  };
  auto p = std::make_shared<Parsed>();
  CLI::App* s = app.add_subcommand("serve", "Run the DDS positioning server");
  s->add_option("--config", p->config, "JSON configuration file (keys as the flags); flags override it")
      ->check(CLI::ExistingFile);
  p->bound = std::make_unique<service::BoundFlags<ServerConfig>>(p->table, *s, p->flags);
  // Hidden (bench/e2e_throughput.sh): same reader and QoS, epochs only counted.
  s->add_flag("--null-sink", p->flags.null_sink, "")->group("");
  return [p] {
    ServerConfig cfg;
    if (!p->config.empty()) server::load_json_config(p->config, cfg);
    p->bound->apply(cfg);
    cfg.null_sink = p->flags.null_sink;
    return run_serve(cfg);
  };
}

}  // namespace urbantoll::cli
