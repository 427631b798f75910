// Configuration of `urbantoll serve`, described once (config_options()): each option's flag, its
// JSON key (the same name) and its default (the ServerConfig below). JSON file first, then flags.
#pragma once

#include <string>
#include <vector>

#include "common/option_table.hpp"
#include "common/charging_settings.hpp"
#include "common/positioning_settings.hpp"
#include "common/split_list.hpp"

namespace urbantoll::server {

struct ServerConfig {
  int domain = 0;
  std::string db = "urbantoll.db";
  int workers = 2;
  int metrics_port = 9464;  // 0 = no metrics endpoint
  std::vector<std::string> nav;
  service::PositioningSettings positioning;  // as `urbantoll solve` takes them (mode, mask, weights, ...)
  service::ChargingSettings charging;        // --zones, --tariffs and their options, as `solve` takes them
  std::string profile;                       // Fast DDS XML profiles file, empty = programmatic QoS
  double duration_s = 0.0;                   // 0 = until SIGINT / SIGTERM
  std::size_t queue_capacity = 20000;        // epochs per shard queue before the reader waits
  double time_window_s = 86400.0;            // epochs beyond the server clock + this are refused
  std::string allow_list;                    // file of admitted vehicle ids, empty = admit every valid id
  double idle_timeout_s = 600.0;             // evict vehicles silent this long (0 = never)
  std::size_t max_vehicles = 200000;         // new vehicles beyond this are refused (vehicle_limit)
  std::string sender_positions = "verify";   // verify | trust: sender-supplied satellite positions
  double commit_delay_s = 1.0;  // a fix row is committed at most this long after its epoch (<= 1 s)
  std::string interfaces;       // DDS network interfaces (addresses, comma-separated); see docs/security.md
  std::string security_dir;     // DDS Security files (deploy/security/make-certs.sh), empty = off
  std::string identity = "server";  // whose certificate and permissions in security_dir
  bool null_sink = false;           // hidden --null-sink: take and count epochs only (bench); no JSON key
};

/// Every option of `serve` but --config and the hidden --null-sink, in --help order.
std::vector<service::Option<ServerConfig>> config_options();

/// Overrides fields of cfg with the keys present in a JSON file; throws std::runtime_error on
/// an unreadable file, a syntax error, an unknown key or a value of the wrong type.
void load_json_config(const std::string& path, ServerConfig& cfg);

/// Throws std::invalid_argument when a field is out of range.
void validate(const ServerConfig& cfg);

using service::split_commas;

}  // namespace urbantoll::server
