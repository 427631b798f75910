#include "server/server_config.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace urbantoll::server {
namespace {

using Opt = service::Option<ServerConfig>;

template <class T, class Access>
Opt opt(const char* key, const char* help, Access access) {
  return service::option<ServerConfig, T>(key, help, access);
}

/// `nav`: a comma-separated string on the command line and in JSON, or a JSON array.
Opt nav_option() {
  Opt o;
  o.key = "nav";
  o.help = "Navigation file(s), comma-separated, read at start";
  o.add_flag = [help = o.help](CLI::App& app, ServerConfig& c) {
    return app.add_option("--nav", c.nav, help)->delimiter(',');
  };
  o.read_json = [](const nlohmann::json& v, ServerConfig& c) {
    c.nav = v.is_array() ? v.get<std::vector<std::string>>() : split_commas(v.get<std::string>());
  };
  o.copy = [](const ServerConfig& from, ServerConfig& to) { to.nav = from.nav; };
  return o;
}

std::vector<Opt> make_options() {
  std::vector<Opt> t = {
      opt<int>(
          "domain", "DDS domain id", [](ServerConfig & c) -> auto& { return c.domain; }),
      opt<std::string>(
          "db", "Store: a SQLite file (the embedded default) or a postgresql:// URL",
          [](ServerConfig & c) -> auto& { return c.db; }),
      opt<int>(
          "workers", "Worker threads (vehicles are sharded over them)",
          [](ServerConfig & c) -> auto& { return c.workers; }),
      opt<int>(
          "metrics-port", "Prometheus /metrics and /health port on 127.0.0.1, 0 = off",
          [](ServerConfig & c) -> auto& { return c.metrics_port; }),
      nav_option(),
  };
  const auto positioning = service::positioning_options<ServerConfig>(
      [](ServerConfig& c) -> service::PositioningSettings& { return c.positioning; });
  t.insert(t.end(), positioning.begin(), positioning.end());
  const auto charging = service::charging_options<ServerConfig>(
      [](ServerConfig& c) -> service::ChargingSettings& { return c.charging; });
  t.insert(t.end(), charging.begin(), charging.end());
  const std::vector<Opt> rest = {
      opt<std::string>(
          "profile", "Fast DDS XML profiles file (e.g. deploy/dds/profiles.xml)",
          [](ServerConfig & c) -> auto& { return c.profile; }),
      opt<double>(
          "duration", "Stop after this many seconds (0 = until SIGINT/SIGTERM)",
          [](ServerConfig & c) -> auto& { return c.duration_s; }),
      opt<std::size_t>(
          "queue-capacity", "Epochs per shard queue before the DDS reader waits",
          [](ServerConfig & c) -> auto& { return c.queue_capacity; }),
      opt<double>(
          "time-window", "Seconds an epoch may be ahead of the server clock (and of its vehicle's last)",
          [](ServerConfig & c) -> auto& { return c.time_window_s; }),
      opt<std::string>(
          "allow-list", "File of admitted vehicle ids (one per line, # comments); reloaded on SIGHUP",
          [](ServerConfig & c) -> auto& { return c.allow_list; }),
      opt<double>(
          "idle-timeout", "Evict vehicles silent this many seconds (0 = never)",
          [](ServerConfig & c) -> auto& { return c.idle_timeout_s; }),
      opt<std::size_t>(
          "max-vehicles", "Vehicles tracked at most; new ones beyond are refused",
          [](ServerConfig & c) -> auto& { return c.max_vehicles; }),
      opt<std::string>(
          "sender-positions",
          "Satellite positions sent with epochs: verify (against broadcast ephemerides; "
          "unverifiable caps the fix at unchecked) | trust",
          [](ServerConfig & c) -> auto& { return c.sender_positions; }),
      opt<double>(
          "commit-delay", "Seconds within which a fix is committed (<= 1)",
          [](ServerConfig & c) -> auto& { return c.commit_delay_s; }),
      opt<std::string>(
          "interfaces", "DDS network interfaces: addresses, comma-separated, or all (docs/security.md)",
          [](ServerConfig & c) -> auto& { return c.interfaces; }),
      opt<std::string>(
          "security", "DDS Security: folder of deploy/security/make-certs.sh (CA, governance, certificates)",
          [](ServerConfig & c) -> auto& { return c.security_dir; }),
      opt<std::string>(
          "identity", "With --security: the certificate to use",
          [](ServerConfig & c) -> auto& { return c.identity; }),
  };
  t.insert(t.end(), rest.begin(), rest.end());
  return t;
}

}  // namespace

std::vector<service::Option<ServerConfig>> config_options() { return make_options(); }

void load_json_config(const std::string& path, ServerConfig& cfg) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read config " + path);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);  // the whole file: text after the object is an error
    if (!j.is_object()) throw std::runtime_error("top level must be an object");
    const std::vector<Opt> table = config_options();
    for (const auto& [key, value] : j.items()) {
      const Opt* o = service::find_option(table, key);
      if (!o) throw std::runtime_error("unknown key \"" + key + "\"");
      o->read_json(value, cfg);
    }
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error("config " + path + ": " + e.what());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("config " + path + ": " + e.what());
  }
}

void validate(const ServerConfig& cfg) {
  if (cfg.domain < 0 || cfg.domain > 232) throw std::invalid_argument("domain must be in [0, 232]");
  if (cfg.workers < 1 || cfg.workers > 256) throw std::invalid_argument("workers must be in [1, 256]");
  if (cfg.metrics_port < 0 || cfg.metrics_port > 65535)
    throw std::invalid_argument("metrics-port must be in [0, 65535]");
  if (cfg.duration_s < 0) throw std::invalid_argument("duration must be >= 0");
  if (cfg.queue_capacity < 1) throw std::invalid_argument("queue-capacity must be >= 1");
  if (!(cfg.time_window_s > 0)) throw std::invalid_argument("time-window must be > 0");
  if (!(cfg.idle_timeout_s >= 0)) throw std::invalid_argument("idle-timeout must be >= 0");
  (void)service::to_pipeline_options(cfg.positioning);  // throws for an unknown mode, a bad weight, ...
  if (cfg.charging.enabled()) service::check_charging(cfg.charging, !cfg.positioning.roads.empty());
  if (cfg.db.empty()) throw std::invalid_argument("db must not be empty");
  if (cfg.max_vehicles < 1 || cfg.max_vehicles > 5000000)
    throw std::invalid_argument("max-vehicles must be in [1, 5000000]");
  if (cfg.sender_positions != "verify" && cfg.sender_positions != "trust")
    throw std::invalid_argument("sender-positions must be verify or trust");
  if (!(cfg.commit_delay_s >= 0.001 && cfg.commit_delay_s <= 1.0))
    throw std::invalid_argument("commit-delay must be in [0.001, 1] s");
}

}  // namespace urbantoll::server
