#include "gnss/solver/position_engine.hpp"

namespace urbantoll::gnss {
namespace {

PositionEngineOptions with_nav_klobuchar(PositionEngineOptions o, const NavStore* nav) {
  if (nav) {
    if (!o.wls.gps_klobuchar.valid) o.wls.gps_klobuchar = nav->gps_klobuchar;
    if (!o.wls.beidou_klobuchar.valid) o.wls.beidou_klobuchar = nav->beidou_klobuchar;
  }
  return o;
}

}  // namespace

PipelineOptions pipeline_options(const PositionEngineOptions& o) {
  PipelineOptions p;
  p.mode = o.mode;
  p.build = o.build;
  p.wls = o.wls;
  p.cn0_reference.adaptive = o.adaptive_cn0_reference;
  p.cn0_reference.quantile = o.cn0_reference_quantile;
  p.p_false_alarm = o.p_false_alarm;
  p.p_missed_detection = o.p_missed_detection;
  p.fde.max_exclusions = o.max_exclusions;
  p.fde.max_gdop = o.max_gdop;
  p.consensus.trials = o.consensus_trials;
  p.consensus.inlier_sigma = o.inlier_sigma;
  p.tracking.filter = o.tracking;
  p.tracking.divergence_m = o.divergence_m;
  p.tracking.divergence_epochs = o.divergence_epochs;
  return p;
}

PositionEngine::PositionEngine(PositionEngineOptions options, const NavStore* nav,
                               std::shared_ptr<const IntegrityThresholds> thresholds)
    : options_(with_nav_klobuchar(std::move(options), nav)),
      nav_(nav),
      pipeline_(pipeline_options(options_), std::move(thresholds)) {}

}  // namespace urbantoll::gnss
