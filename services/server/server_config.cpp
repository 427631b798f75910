#include "server/server_config.hpp"

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "gnss/solver/position_engine.hpp"

namespace urbantoll::server {

void load_json_config(const std::string& path, ServerConfig& cfg) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read config " + path);
  nlohmann::json j;
  try {
    in >> j;
    if (!j.is_object()) throw std::runtime_error("top level must be an object");
    for (const auto& [key, value] : j.items()) {
      if (key == "domain") {
        cfg.domain = value.get<int>();
      } else if (key == "db") {
        cfg.db = value.get<std::string>();
      } else if (key == "workers") {
        cfg.workers = value.get<int>();
      } else if (key == "metrics-port" || key == "metrics_port") {
        cfg.metrics_port = value.get<int>();
      } else if (key == "nav") {
        cfg.nav =
            value.is_array() ? value.get<std::vector<std::string>>() : split_commas(value.get<std::string>());
      } else if (key == "mode") {
        cfg.mode = value.get<std::string>();
      } else if (key == "profile") {
        cfg.profile = value.get<std::string>();
      } else if (key == "duration") {
        cfg.duration_s = value.get<double>();
      } else if (key == "queue-capacity" || key == "queue_capacity") {
        cfg.queue_capacity = value.get<std::size_t>();
      } else if (key == "time-window" || key == "time_window") {
        cfg.time_window_s = value.get<double>();
      } else if (key == "allow-list" || key == "allow_list") {
        cfg.allow_list = value.get<std::string>();
      } else if (key == "idle-timeout" || key == "idle_timeout") {
        cfg.idle_timeout_s = value.get<double>();
      } else if (key == "max-vehicles" || key == "max_vehicles") {
        cfg.max_vehicles = value.get<std::size_t>();
      } else if (key == "sender-positions" || key == "sender_positions") {
        cfg.sender_positions = value.get<std::string>();
      } else if (key == "commit-delay" || key == "commit_delay") {
        cfg.commit_delay_s = value.get<double>();
      } else if (key == "interfaces") {
        cfg.interfaces = value.get<std::string>();
      } else if (key == "security") {
        cfg.security_dir = value.get<std::string>();
      } else if (key == "identity") {
        cfg.identity = value.get<std::string>();
      } else {
        throw std::runtime_error("unknown key \"" + key + "\"");
      }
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
  (void)gnss::solve_mode_from_string(cfg.mode);  // throws for an unknown mode
  if (cfg.db.empty()) throw std::invalid_argument("db must not be empty");
  if (cfg.max_vehicles < 1 || cfg.max_vehicles > 5000000)
    throw std::invalid_argument("max-vehicles must be in [1, 5000000]");
  if (cfg.sender_positions != "verify" && cfg.sender_positions != "trust")
    throw std::invalid_argument("sender-positions must be verify or trust");
  if (!(cfg.commit_delay_s >= 0.001 && cfg.commit_delay_s <= 1.0))
    throw std::invalid_argument("commit-delay must be in [0.001, 1] s");
}

}  // namespace urbantoll::server
