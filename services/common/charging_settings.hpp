// The charging options a user sets, by name, the same for `solve` and `serve` (flags, and the
// server's JSON file), and the charging context they load (zones, tariff, road network).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "common/option_table.hpp"
#include "tolling/charging/charging_context.hpp"
#include "tolling/charging/charging_options.hpp"

namespace urbantoll::service {

struct ChargingSettings {
  std::string zones;    // zones file (GeoJSON, Berlin LEZ JSON); empty = no charging
  std::string tariffs;  // tariff JSON (docs/tolling.md)
  double trip_silence_s = charging::ChargingOptions{}.trip_silence_s;
  double bridge_max_s = charging::ChargingOptions{}.bridge_max_s;
  double bridge_max_m = charging::ChargingOptions{}.bridge_max_m;
  double max_hpl_m = charging::ChargingOptions{}.max_hpl_m;
  double min_road_margin = charging::ChargingOptions{}.min_road_margin;
  int min_nsat = charging::ChargingOptions{}.min_nsat;
  int min_trench_los = charging::ChargingOptions{}.min_trench_los;
  std::string degraded = charging::to_string(charging::ChargingOptions{}.degraded_policy);
  std::string bridged = charging::to_string(charging::ChargingOptions{}.bridged_policy);
  std::string path = charging::to_string(charging::ChargingOptions{}.path_method);
  double route_sigma_m = charging::ChargingOptions{}.route.sigma_m;
  double route_beta_m = charging::ChargingOptions{}.route.beta_m;
  double route_heading_kappa = charging::ChargingOptions{}.route.heading_kappa;
  double certain_margin = charging::ChargingOptions{}.certain_margin;
  bool enabled() const { return !zones.empty() || !tariffs.empty(); }
};

/// The options; throws std::invalid_argument for an unknown policy name or, through
/// ChargingOptions::validate, a value out of range.
charging::ChargingOptions to_charging_options(const ChargingSettings& s);

/// Checks the settings without reading the files: both --zones and --tariffs, a road network
/// (`have_roads`: charges follow the matched road path) and valid options; std::invalid_argument.
void check_charging(const ChargingSettings& s, bool have_roads);

/// Loads the zones and the tariff and makes the context over `network` (read from `roads_path`,
/// named in messages). Throws std::invalid_argument when only one of zones / tariffs is given or
/// there is no network (charging follows the matched road path: --roads is required), the files'
/// own located errors, and std::runtime_error for input that could never be charged: a zone the
/// tariff prices that the zones file lacks (both files, the missing ids and the ids the file
/// defines), or no zone the tariff prices with a road of the network inside it (a zones file for
/// another city: both files and their lon/lat boxes). `summary` (optional) gets one line for the
/// log: zones, tariff. `warnings` (optional) gets one line per priced zone no road enters while
/// others do (those are charged as usual); without `warnings` they are appended to the summary.
std::shared_ptr<const charging::ChargingContext> load_charging(
    const ChargingSettings& s, std::shared_ptr<const map::RoadNetwork> network, const std::string& roads_path,
    std::string* summary = nullptr, std::vector<std::string>* warnings = nullptr);

template <class Config, class Access>
std::vector<Option<Config>> charging_options(Access access) {
  using S = ChargingSettings;
  auto field = [access](auto member) {
    return [ access, member ](Config & c) -> auto& { return access(c).*member; };
  };
  return {
      option<Config, std::string>(
          "zones", "Charging zones (GeoJSON polygons, Berlin LEZ JSON); needs --roads", field(&S::zones)),
      option<Config, std::string>("tariffs", "Tariff JSON (docs/tolling.md); with --zones",
                                  field(&S::tariffs)),
      option<Config, double>("trip-silence", "With --zones: a trip closes after this silence [s]",
                             field(&S::trip_silence_s)),
      option<Config, double>("bridge-max-s",
                             "With --zones: gaps up to this long [s] are bridged along the network",
                             field(&S::bridge_max_s)),
      option<Config, double>("bridge-max-m", "With --zones: gaps up to this network distance [m] are bridged",
                             field(&S::bridge_max_m)),
      option<Config, double>("evidence-max-hpl", "With --zones: good evidence needs HPL <= this [m]",
                             field(&S::max_hpl_m)),
      option<Config, double>("evidence-min-margin",
                             "With --zones: good evidence needs a road selection margin >= this (0 = off)",
                             field(&S::min_road_margin)),
      option<Config, int>("evidence-min-nsat", "With --zones: good evidence needs this many satellites used",
                          field(&S::min_nsat)),
      option<Config, int>("evidence-min-los",
                          "With --zones: good evidence needs this many trench LOS satellites (0 = off)",
                          field(&S::min_trench_los)),
      option<Config, std::string>("degraded", "With --zones: degraded metres: charge | lower_bound | hold",
                                  field(&S::degraded)),
      option<Config, std::string>("bridged", "With --zones: bridged metres: charge | lower_bound | hold",
                                  field(&S::bridged)),
      option<Config, std::string>("charge-path",
                                  "With --zones: the charged path: decoded (the route HMM) | fix_steps "
                                  "(the baseline: matched fixes joined along the network)",
                                  field(&S::path)),
      option<Config, double>("route-sigma", "With --zones: route decoder, fix-to-road sigma [m]",
                             field(&S::route_sigma_m)),
      option<Config, double>("route-beta", "With --zones: route decoder, route-vs-travelled scale [m]",
                             field(&S::route_beta_m)),
      option<Config, double>("route-heading-kappa",
                             "With --zones: route decoder, heading concentration (0 = off)",
                             field(&S::route_heading_kappa)),
      option<Config, double>("certain-margin",
                             "With --zones: decoded route lead (log) from which its metres are good evidence",
                             field(&S::certain_margin)),
  };
}

}  // namespace urbantoll::service
