#include "sim/output/scenario_json.hpp"

#include <nlohmann/json.hpp>

#include "gnss/core/constants.hpp"

namespace urbantoll::sim {

std::string scenario_json(const ScenarioInfo& info, const Simulator& sim, const map::CityMap& map) {
  using nlohmann::ordered_json;
  const SimulatorOptions& o = sim.options();
  ordered_json j;
  j["program"] = "urbantoll sim";
  j["version"] = info.version;
  j["seed"] = o.seed;
  j["source"] = {{"kind", info.source_kind}, {"name", info.source}};
  j["nav_files"] = info.nav_files;
  j["start"] = {{"iso_gpst", o.start.to_iso()}, {"week", o.start.week()}, {"tow_s", o.start.tow_s()}};
  j["duration_s"] = o.duration_s;
  j["rate_hz"] = o.rate_hz;
  j["epochs"] = sim.epoch_count();
  j["vehicles"] = sim.vehicle_ids();
  j["systems"] = info.systems;
  j["origin"] = {{"lat_deg", map.origin.lat_rad * gnss::kRadToDeg},
                 {"lon_deg", map.origin.lon_rad * gnss::kRadToDeg},
                 {"height_m", map.origin.height_m},
                 {"overridden", info.origin_overridden}};
  j["map"] = {
      {"nodes", map.nodes.size()}, {"segments", map.segments.size()}, {"buildings", map.buildings.size()}};
  j["route"] = o.route;
  j["elevation_mask_deg"] = o.elevation_mask_rad * gnss::kRadToDeg;
  j["switches"] = {{"noise", o.noise},
                   {"atmosphere", o.atmosphere},
                   {"multipath", o.multipath},
                   {"receiver_clock", o.receiver_clock},
                   {"carrier", o.carrier}};
  j["ray_tracer"] = {{"max_bounces", info.tracer.max_bounces},
                     {"max_reflection_distance_m", info.tracer.max_reflection_distance_m},
                     {"grid_cell_m", info.tracer.grid_cell_m},
                     {"orientation_tolerance_deg", info.tracer.orientation_tolerance_rad * gnss::kRadToDeg}};
  j["signal_strength"] = {{"cn0_zenith_dbhz", o.strength.cn0_zenith_dbhz},
                          {"cn0_horizon_dbhz", o.strength.cn0_horizon_dbhz},
                          {"reflection_loss_db", o.strength.reflection_loss_db},
                          {"polarization_loss_db", o.strength.polarization_loss_db},
                          {"fading_sigma_db", o.strength.fading_sigma_db},
                          {"tracking_threshold_dbhz", o.strength.tracking_threshold_dbhz}};
  j["dll"] = {{"correlator_spacing_chips", o.dll.correlator_spacing_chips},
              {"loop_bandwidth_hz", o.dll.loop_bandwidth_hz},
              {"integration_time_s", o.dll.integration_time_s},
              {"pll_bandwidth_hz", o.dll.pll_bandwidth_hz}};
  j["receiver_clock"] = {{"initial_bias_max_s", o.clock.initial_bias_max_s},
                         {"initial_drift_sigma_sps", o.clock.initial_drift_sigma_sps},
                         {"h0", o.clock.h0},
                         {"h_minus2", o.clock.h_minus2}};
  const TruthIonosphere& iono = sim.ionosphere();
  j["truth_ionosphere"] = {{"model",
                            "Klobuchar vertical x slowly varying scale + travelling wave, thin shell, "
                            "single-layer mapping"},
                           {"shell_height_m", iono.options().shell_height_m},
                           {"scale_mean", iono.scale_mean()},
                           {"scale_amplitude", iono.options().scale_amplitude},
                           {"scale_period_s", iono.options().scale_period_s},
                           {"wave_amplitude_m", iono.options().wave_amplitude_m},
                           {"wave_length_m", iono.options().wave_length_m},
                           {"wave_period_s", iono.options().wave_period_s}};
  const TruthTroposphere& tropo = sim.troposphere();
  j["truth_troposphere"] = {
      {"model", "Hopfield, Hopfield mapping"},        {"pressure_hpa", tropo.meteo().pressure_hpa},
      {"temperature_k", tropo.meteo().temperature_k}, {"relative_humidity", tropo.meteo().relative_humidity},
      {"zenith_dry_m", tropo.zenith_dry_m()},         {"zenith_wet_m", tropo.zenith_wet_m()}};
  j["traffic"] = {{"speed_factor_min", o.traffic.speed_factor_min},
                  {"speed_factor_max", o.traffic.speed_factor_max},
                  {"acceleration_mps2", o.traffic.acceleration_mps2},
                  {"deceleration_mps2", o.traffic.deceleration_mps2},
                  {"turn_speed_mps", o.traffic.turn_speed_mps},
                  {"turn_angle_deg", o.traffic.turn_angle_rad * gnss::kRadToDeg},
                  {"stop_probability", o.traffic.stop_probability},
                  {"stop_min_s", o.traffic.stop_min_s},
                  {"stop_max_s", o.traffic.stop_max_s},
                  {"lateral_wander_max_m", o.traffic.lateral_wander_max_m},
                  {"lateral_wander_wavelength_min_m", o.traffic.lateral_wander_wavelength_min_m},
                  {"lateral_wander_wavelength_max_m", o.traffic.lateral_wander_wavelength_max_m},
                  {"antenna_height_m", o.traffic.antenna_height_m},
                  {"step_s", o.traffic.step_s}};
  j["warnings"] = info.warnings;
  j["observations"] = {
      {"total", info.observations}, {"LOS", info.los}, {"MULTIPATH", info.multipath}, {"NLOS", info.nlos}};
  return j.dump(2) + "\n";
}

}  // namespace urbantoll::sim
