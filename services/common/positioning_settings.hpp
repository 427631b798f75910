// The positioning options a user sets, by name, the same for `solve` and `serve` (flags, and the
// server's JSON file): one table, mapped onto gnss::PipelineOptions, whose validate() checks them.
#pragma once

#include <string>
#include <vector>

#include "common/option_table.hpp"
#include "gnss/solver/positioning_pipeline.hpp"

namespace urbantoll::service {

struct PositioningSettings {
  std::string mode = gnss::to_string(gnss::PipelineOptions{}.mode);
  std::string systems = "GRECJ";
  double elmask_deg = gnss::WlsOptions{}.elevation_mask_rad * gnss::kRadToDeg;
  std::string iono = "klobuchar";
  std::string tropo = "niell";
  std::string weight = "cn0";
  double pfa = gnss::PipelineOptions{}.p_false_alarm;
  double pmd = gnss::PipelineOptions{}.p_missed_detection;
  int max_exclusions = gnss::WlsFdeOptions{}.max_exclusions;
  double sigma_cn0_m = gnss::WlsOptions{}.sigma_cn0_m;
  double cn0_ref_dbhz = gnss::WlsOptions{}.cn0_ref_dbhz;
  double cn0_decade_db = gnss::WlsOptions{}.cn0_decade_db;
  double inlier_sigma = gnss::ConsensusOptions{}.inlier_sigma;
  int trials = gnss::ConsensusOptions{}.trials;
  // Urban Trench (docs/urban-trench.md): the sections file is loaded by the command.
  std::string trench;  // sections GeoJSON; empty = no trench
  std::string nlos = gnss::to_string(gnss::NlosCorrectionOptions{}.policy);
  std::string trench_fill = gnss::to_string(gnss::NlosCorrectionOptions{}.fill);
  int trench_hypotheses = gnss::TrenchOptions{}.lateral_hypotheses;
  int trench_max_reflections = gnss::NlosCorrectionOptions{}.max_reflections;
  // Map-aided positioning (docs/map-matching.md): the roads file is loaded by the command.
  std::string roads;  // .osm / .osm.pbf / roads.geojson; empty = no map aiding
  std::string road_method = gnss::to_string(gnss::MapAidedOptions{}.method);
  std::string road_selection = gnss::to_string(gnss::MapAidedOptions{}.selection);
  double road_radius_m = gnss::MapAidedOptions{}.candidate_radius_m;
  int road_candidates = gnss::MapAidedOptions{}.max_candidates;
  std::string drive_side = gnss::MapAidedOptions{}.drive_on_right ? "right" : "left";
  int road_lag = gnss::MapAidedOptions{}.decoder.lag_epochs;
  /// on: the roads aid the positioning (and are the charging's map); off: the roads only serve
  /// the charging's route decoder, which then reads fixes made without the map; auto: off when
  /// charging, else on (the route decoder recovers more of the route from fixes made without the
  /// map: docs/results/map-matching.md).
  std::string map_aid = "auto";
  /// Whether the positioning uses the roads (--map-aid), given whether the run charges; throws
  /// std::invalid_argument for a value other than on / off / auto.
  bool map_aided(bool charging) const;
};

/// Maps the settings onto the pipeline's options; throws std::invalid_argument for a name that is
/// not one (mode, systems, iono, tropo, weight) or, through PipelineOptions::validate, a value out
/// of range, so `solve` and `serve` refuse the same values with the same message.
gnss::PipelineOptions to_pipeline_options(const PositioningSettings& s);

/// The settings' options for a config that holds them at `access(config)`.
template <class Config, class Access>
std::vector<Option<Config>> positioning_options(Access access) {
  using S = PositioningSettings;
  auto field = [access](auto member) {
    return [ access, member ](Config & c) -> auto& { return access(c).*member; };
  };
  return {
      option<Config, std::string>("mode", "spp | raim | robust | track", field(&S::mode)),
      option<Config, std::string>("systems", "Constellations to use: letters of GRECJ", field(&S::systems)),
      option<Config, double>("elmask", "Elevation mask [deg]", field(&S::elmask_deg)),
      option<Config, std::string>("iono", "Ionosphere: klobuchar | none", field(&S::iono)),
      option<Config, std::string>(
          "tropo",
          "Troposphere: niell (Saastamoinen + Niell mapping) | saastamoinen (1/cos z, as RTKLIB) | none",
          field(&S::tropo)),
      option<Config, std::string>("weight", "Weighting: cn0 | elevation | rtklib | uniform",
                                  field(&S::weight)),
      option<Config, double>("pfa", "RAIM false-alarm probability", field(&S::pfa)),
      option<Config, double>("pmd", "RAIM missed-detection probability", field(&S::pmd)),
      option<Config, int>("max-exclusions", "RAIM exclusions per epoch at most", field(&S::max_exclusions)),
      option<Config, double>("sigma-cn0", "C/N0 weighting: sigma [m] at --cn0-ref", field(&S::sigma_cn0_m)),
      option<Config, double>("cn0-ref", "C/N0 weighting: reference C/N0 [dBHz]", field(&S::cn0_ref_dbhz)),
      option<Config, double>("cn0-decade", "C/N0 weighting: dB below the reference per tenfold sigma",
                             field(&S::cn0_decade_db)),
      option<Config, double>("inlier-sigma", "Robust mode: consistency bound in sigmas",
                             field(&S::inlier_sigma)),
      option<Config, int>("trials", "Robust mode: satellite subsets tried per epoch", field(&S::trials)),
      option<Config, std::string>("trench", "Urban Trench street sections (GeoJSON, docs/urban-trench.md)",
                                  field(&S::trench)),
      option<Config, std::string>("nlos", "With --trench: keep | exclude (LOS-only) | correct (mixed)",
                                  field(&S::nlos)),
      option<Config, std::string>(
          "trench-fill", "With --nlos correct: all | until-solvable (the paper: only as many as needed)",
          field(&S::trench_fill)),
      option<Config, int>("trench-hypotheses",
                          "With --trench: lateral positions tried across the street (1 = the section's P)",
                          field(&S::trench_hypotheses)),
      option<Config, int>("trench-max-reflections",
                          "With --nlos correct: NLOS ranges of more reflections are dropped, not corrected",
                          field(&S::trench_max_reflections)),
      option<Config, std::string>(
          "roads", "Road map for map-aided positioning: .osm, .osm.pbf or roads GeoJSON", field(&S::roads)),
      option<Config, std::string>(
          "road-method",
          "With --roads: elimination (3 satellites suffice) | fusion (road plane as an observation)",
          field(&S::road_method)),
      option<Config, std::string>(
          "road-selection",
          "With --roads: decoder (segment sequence over time) | residual (the paper, per epoch)",
          field(&S::road_selection)),
      option<Config, double>("road-radius", "With --roads: candidate segments within this of the prior [m]",
                             field(&S::road_radius_m)),
      option<Config, int>("road-candidates", "With --roads: candidate segments per epoch at most",
                          field(&S::road_candidates)),
      option<Config, int>(
          "road-lag",
          "With --roads and the decoder: epochs a segment decision waits for the road taken after it",
          field(&S::road_lag)),
      option<Config, std::string>("map-aid",
                                  "With --roads: on (the roads aid the positioning) | off (they serve the "
                                  "charging only) | auto (off when charging, else on)",
                                  field(&S::map_aid)),
      option<Config, std::string>("drive-side", "With --roads: right | left (which half of a two-way road)",
                                  field(&S::drive_side)),
  };
}

}  // namespace urbantoll::service
