#include "common/positioning_settings.hpp"

#include <stdexcept>

namespace urbantoll::service {

/// Maps the flags onto the pipeline's options; their ranges are checked by the library
/// (PipelineOptions::validate), so `solve` and `serve` refuse the same values with the same message.
gnss::PipelineOptions to_pipeline_options(const PositioningSettings& a) {
  gnss::PipelineOptions o;
  o.mode = gnss::solve_mode_from_string(a.mode);
  o.build.system_mask = gnss::system_mask_from_string(a.systems);
  o.wls.elevation_mask_rad = a.elmask_deg * gnss::kDegToRad;
  if (a.iono == "klobuchar")
    o.wls.iono = gnss::IonoModel::Klobuchar;
  else if (a.iono == "none")
    o.wls.iono = gnss::IonoModel::None;
  else
    throw std::invalid_argument("--iono must be klobuchar or none");
  if (a.tropo == "niell") {
    o.wls.tropo_mapping = gnss::TropoMapping::Niell;
  } else if (a.tropo == "saastamoinen") {  // RTKLIB's single-mode model: 1/cos(z) mapping
    o.wls.tropo_mapping = gnss::TropoMapping::Cosecant;
  } else if (a.tropo == "none") {
    o.wls.troposphere = false;
  } else {
    throw std::invalid_argument("--tropo must be niell, saastamoinen or none");
  }
  if (a.weight == "elevation")
    o.wls.weighting = gnss::WeightModel::Elevation;
  else if (a.weight == "cn0")
    o.wls.weighting = gnss::WeightModel::Cn0;
  else if (a.weight == "rtklib")
    o.wls.weighting = gnss::WeightModel::Rtklib;
  else if (a.weight == "uniform")
    o.wls.weighting = gnss::WeightModel::Uniform;
  else
    throw std::invalid_argument("--weight must be cn0, elevation, rtklib or uniform");
  o.p_false_alarm = a.pfa;
  o.p_missed_detection = a.pmd;
  o.fde.max_exclusions = a.max_exclusions;
  o.wls.sigma_cn0_m = a.sigma_cn0_m;
  o.wls.cn0_ref_dbhz = a.cn0_ref_dbhz;
  o.wls.cn0_decade_db = a.cn0_decade_db;
  o.consensus.inlier_sigma = a.inlier_sigma;
  o.consensus.trials = a.trials;
  o.trench.correction.policy = gnss::nlos_policy_from_string(a.nlos);
  o.trench.correction.fill = gnss::mixed_fill_from_string(a.trench_fill);
  o.trench.lateral_hypotheses = a.trench_hypotheses;
  o.trench.correction.max_reflections = a.trench_max_reflections;
  o.map_aided.method = gnss::road_method_from_string(a.road_method);
  o.map_aided.selection = gnss::road_selection_from_string(a.road_selection);
  o.map_aided.candidate_radius_m = a.road_radius_m;
  o.map_aided.max_candidates = a.road_candidates;
  if (a.drive_side != "right" && a.drive_side != "left")
    throw std::invalid_argument("unknown drive-side '" + a.drive_side + "' (right|left)");
  o.map_aided.drive_on_right = a.drive_side == "right";
  o.map_aided.decoder.lag_epochs = a.road_lag;
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  return o;
}

bool PositioningSettings::map_aided(bool charging) const {
  if (map_aid == "on") return true;
  if (map_aid == "off") return false;
  if (map_aid == "auto") return !charging;
  throw std::invalid_argument("--map-aid must be on, off or auto, not '" + map_aid + "'");
}

}  // namespace urbantoll::service
