#include "gnss/solver/positioning_pipeline.hpp"

#include <stdexcept>

namespace urbantoll::gnss {

std::string PipelineOptions::validate() const {
  if (!(p_false_alarm > 0.0 && p_false_alarm < 1.0) ||
      !(p_missed_detection > 0.0 && p_missed_detection < 1.0))
    return "p_false_alarm and p_missed_detection must be in (0, 1)";
  if (build.system_mask == 0) return "no constellation selected";
  if (!(build.min_range_m < build.max_range_m)) return "min_range_m must be below max_range_m";
  for (const std::string& e :
       {wls.validate(), cn0_reference.validate(), fde.validate(), consensus.validate(), tracking.validate()})
    if (!e.empty()) return e;
  return {};
}

std::unique_ptr<Estimator> make_estimator(const PipelineOptions& o,
                                          std::shared_ptr<const IntegrityThresholds> thresholds) {
  switch (o.mode) {
    case SolveMode::Spp:
    case SolveMode::Raim: {
      WlsFdeOptions fde = o.fde;
      fde.exclude = o.mode == SolveMode::Raim;
      return std::make_unique<WlsFdeEstimator>(fde, std::move(thresholds));
    }
    case SolveMode::Robust:
      return std::make_unique<ConsensusEstimator>(o.consensus, o.fde, std::move(thresholds));
    case SolveMode::Track:
      return std::make_unique<TrackingEstimator>(
          o.tracking, std::make_unique<ConsensusEstimator>(o.consensus, o.fde, thresholds), thresholds);
  }
  throw std::invalid_argument("unknown solve mode");
}

namespace {
std::shared_ptr<const IntegrityThresholds> thresholds_for(const PipelineOptions& o,
                                                          std::shared_ptr<const IntegrityThresholds> given) {
  if (const std::string e = o.validate(); !e.empty()) throw std::invalid_argument(e);
  if (given && given->p_false_alarm() == o.p_false_alarm &&
      given->p_missed_detection() == o.p_missed_detection)
    return given;
  return std::make_shared<const IntegrityThresholds>(o.p_false_alarm, o.p_missed_detection);
}
}  // namespace

PositioningPipeline::PositioningPipeline(PipelineOptions options,
                                         std::shared_ptr<const IntegrityThresholds> thresholds)
    : options_(std::move(options)),
      thresholds_(thresholds_for(options_, std::move(thresholds))),
      estimator_(make_estimator(options_, thresholds_)),
      cn0_(options_.cn0_reference, options_.wls.cn0_ref_dbhz),
      epoch_wls_(options_.wls) {}

Fix PositioningPipeline::rejected(const ObsEpoch& epoch, EpochOrder::Verdict verdict) const {
  Fix fix;
  fix.time = epoch.time;
  fix.stamp_s = epoch.stamp_s;
  fix.gps_time_valid = epoch.gps_time_valid;
  fix.mode = options_.mode;
  fix.status = FixStatus::Rejected;
  fix.reason =
      verdict == EpochOrder::Verdict::Duplicate ? FixReason::DuplicateEpoch : FixReason::EpochOutOfOrder;
  fix.satellites_in = static_cast<int>(epoch.sats.size());
  return fix;
}

Fix PositioningPipeline::solve(const ObsEpoch& epoch, const SolveContext& context) {
  // Time must advance: a repeated or older epoch is refused and counted; it still gets its row.
  if (const auto v = order_.admit(epoch.time); v != EpochOrder::Verdict::Next) return rejected(epoch, v);
  MeasurementSet ms;
  BuildCounters c;
  build_measurements(epoch, context.nav, options_.build, ms, &c);
  counters_.input += c.input;
  counters_.no_ephemeris += c.no_ephemeris;
  counters_.bad_range += c.bad_range;
  counters_.system_off += c.system_off;
  Fix fix =
      solve_measurements(ms, epoch.time, epoch.gps_time_valid ? day_of_year(epoch.time) : 180.0, context);
  const bool too_few = fix.reason == FixReason::TooFewSatellites || fix.reason == FixReason::NoMeasurements;
  if (too_few && c.no_ephemeris > 0) fix.reason = FixReason::NoEphemeris;
  fix.stamp_s = epoch.stamp_s;
  fix.gps_time_valid = epoch.gps_time_valid;
  fix.satellites_in = static_cast<int>(epoch.sats.size());
  return fix;
}

Fix PositioningPipeline::solve_measurements(const MeasurementSet& ms, const GpsTime& time, double doy,
                                            const SolveContext& context) {
  cn0_.observe(ms);
  epoch_wls_.cn0_ref_dbhz = cn0_.reference_dbhz();
  // The snapshot's broadcast ionosphere, unless the options fix one.
  const bool own_gps = options_.wls.gps_klobuchar.valid || !context.nav;
  const bool own_bds = options_.wls.beidou_klobuchar.valid || !context.nav;
  epoch_wls_.gps_klobuchar = own_gps ? options_.wls.gps_klobuchar : context.nav->gps_klobuchar;
  epoch_wls_.beidou_klobuchar = own_bds ? options_.wls.beidou_klobuchar : context.nav->beidou_klobuchar;
  Fix fix;
  const Estimate e = estimator_->estimate(EpochInput{ms, time, doy, epoch_wls_, seed_m_, nullptr}, fix);
  if (e.seeds_next_epoch) seed_m_ = e.single_epoch.position_m;
  fix.mode = options_.mode;
  return fix;
}

}  // namespace urbantoll::gnss
