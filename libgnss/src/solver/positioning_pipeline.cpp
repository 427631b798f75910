#include "gnss/solver/positioning_pipeline.hpp"

#include <cmath>
#include <stdexcept>

#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/map_aided/road_fix.hpp"
#include "gnss/solver/measurement_model.hpp"
#include "gnss/solver/wls.hpp"
#include "gnss/urban_trench/trench_protection.hpp"

namespace urbantoll::gnss {

std::string PipelineOptions::validate() const {
  if (!(p_false_alarm > 0.0 && p_false_alarm < 1.0) ||
      !(p_missed_detection > 0.0 && p_missed_detection < 1.0))
    return "p_false_alarm and p_missed_detection must be in (0, 1)";
  if (build.system_mask == 0) return "no constellation selected";
  if (!(build.min_range_m < build.max_range_m)) return "min_range_m must be below max_range_m";
  for (const std::string& e : {wls.validate(), cn0_reference.validate(), fde.validate(), consensus.validate(),
                               tracking.validate(), trench.validate(), map_aided.validate()})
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
      epoch_wls_(options_.wls),
      trench_(options_.trench),
      map_(options_.map_aided, options_.trench) {}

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
  // Urban Trench stage (when the context gives sections): the estimator sees what it leaves.
  const MeasurementSet* set = &ms;
  TrenchSummary trench;
  if (context.sections) {
    const Eigen::Vector3d prior = trench_prior(ms, time, doy);
    Eigen::Vector2d h;
    const bool moving = heading(h);
    if (prior.isZero()) {
      trench.state = TrenchState::NoPrior;
    } else {
      trench = trench_.apply(ms, prior, moving ? &h : nullptr, *context.sections, epoch_wls_, time.tow_s(),
                             doy, trench_ms_);
      if (trench.state == TrenchState::Applied) set = &trench_ms_;
    }
  }
  Fix fix;
  const EpochInput in{*set, time, doy, epoch_wls_, seed_m_, nullptr};
  const Estimate e = estimator_->estimate(in, fix);
  if (e.seeds_next_epoch) seed_m_ = e.single_epoch.position_m;
  fix.mode = options_.mode;
  fix.trench = trench;
  if (trench.state == TrenchState::Applied) {
    annotate_trench(ms, time, doy, fix);
    if (fix.has_position()) {
      const TrenchProtection pl = trench_protection_level(
          *set, trench_.sats(), trench.width_m, epoch_wls_, time.tow_s(), doy, fix.position_m,
          thresholds_->horizontal_multiplier(), thresholds_->vertical_multiplier());
      fix.trench.hpl_m = pl.hpl_m;
      fix.trench.vpl_m = pl.vpl_m;
    }
  }
  // Map-aided positioning (when the context gives roads), around this epoch's fix.
  if (context.roads) {
    fix.road = match_road(ms, time, doy, context, fix);
    if (fix.road.state == RoadState::Matched) finish_road(ms, in, fix);
    fix.road_revision = map_.revision();
  }
  remember_fix(fix);
  return fix;
}

Eigen::Vector3d PositioningPipeline::trench_prior(const MeasurementSet& ms, const GpsTime& time,
                                                  double doy) const {
  const double age_s = have_last_fix_ ? time - last_fix_time_ : 0.0;
  if (have_last_fix_ && age_s >= 0.0 && age_s <= options_.trench.max_prior_age_s) {
    // Moved on by the smoothed velocity: at 15 m/s a 1 s old fix is a third of a segment behind.
    const Geodetic g = ecef_to_geodetic(last_fix_m_);
    const Eigen::Matrix3d r = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
    const Eigen::Vector3d v_enu(velocity_en_mps_.x(), velocity_en_mps_.y(), 0.0);
    if (!have_velocity_) return last_fix_m_;
    return last_fix_m_ + Eigen::Vector3d(r.transpose() * v_enu * age_s);
  }
  const WlsSolution sol = solve_wls(ms, epoch_wls_, time.tow_s(), doy, seed_m_);
  return sol.valid ? sol.position_m : Eigen::Vector3d::Zero();
}

bool PositioningPipeline::heading(Eigen::Vector2d& out) const {
  if (!have_velocity_ || velocity_en_mps_.norm() < options_.trench.min_heading_speed_mps) return false;
  out = velocity_en_mps_.normalized();
  return true;
}

RoadMatch PositioningPipeline::match_road(const MeasurementSet& ms, const GpsTime& time, double doy,
                                          const SolveContext& context, const Fix& fix) {
  RoadMatch road;
  road.method = options_.map_aided.method;
  // The road cache around this epoch's own fix, else the previous one moved on (too few
  // satellites for the estimator: the road is what will position this epoch).
  const Eigen::Vector3d prior = fix.has_position() ? fix.position_m : trench_prior(ms, time, doy);
  const double time_s = time.week() * 604800.0 + time.tow_s();
  if (prior.isZero() || !prior.allFinite()) {
    road.state = RoadState::NoPrior;
    map_.skip(time_s);
    return road;
  }
  const Eigen::Vector2d h = last_heading_en_;
  // Too few satellites for a fix while a filter tracks the vehicle: its prediction is the prior,
  // and worth weighing into every candidate's solution.
  const bool predicted = !fix.has_position() && options_.mode == SolveMode::Track && have_velocity_;
  return map_.apply(ms, prior, have_heading_ ? &h : nullptr, time_s, *context.roads, context.sections,
                    trench_, epoch_wls_, time.tow_s(), doy, predicted);
}

void PositioningPipeline::finish_road(const MeasurementSet& ms, const EpochInput& in, Fix& fix) {
  // The estimator takes the road as an observation when it can (Track: into its filter, also on
  // fewer satellites than a single-epoch fix needs); otherwise the road-constrained solution is
  // the fix.
  const bool ambiguous = fix.road.margin < options_.map_aided.constrain_min_margin;
  if (ambiguous && fix.has_position()) {
    fix.road.road_solution = false;  // labelled, not constrained
  } else {
    road_models(map_.observations(), ms, in.measurements, road_models_);
    const bool from_estimator = estimator_->apply_road(in, map_.constraint(), road_models_, fix);
    fix.road.road_solution = !from_estimator;
    if (!from_estimator)
      adopt_road_solution(map_.chosen().solution, ms, *thresholds_, epoch_wls_.elevation_mask_rad, fix);
  }
  const RoadProjection p = map_.locate(fix.position_m);
  fix.road.along_m = p.along_m;
  fix.road.lateral_m = p.lateral_m;
  // Heights from fixes with 2 satellites to spare (one clock): a 4-satellite fix's vertical error
  // is tens of metres in a canyon.
  map_.learn_height(fix.position_m, (fix.status == FixStatus::Valid || fix.status == FixStatus::Excluded) &&
                                        fix.satellites_used >= 6);
}

void PositioningPipeline::remember_fix(const Fix& fix) {
  if (!fix.has_position() || !fix.position_m.allFinite()) return;
  const Eigen::Matrix3d r = ecef_to_enu_rotation(fix.geodetic.lat_rad, fix.geodetic.lon_rad);
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  bool have = false;
  if (fix.velocity_mps.squaredNorm() > 0.0) {  // Track: the filter's Doppler-aided velocity
    v = (r * fix.velocity_mps).head<2>();
    have = true;
  } else if (have_last_fix_) {
    const double dt = fix.time - last_fix_time_;
    // Differences of single-epoch fixes (metres of noise each): smoothed, and only over short gaps.
    if (dt > 0.0 && dt <= 5.0) {
      const Eigen::Vector2d dv = (r * (fix.position_m - last_fix_m_)).head<2>() / dt;
      v = have_velocity_ ? Eigen::Vector2d(0.7 * velocity_en_mps_ + 0.3 * dv) : dv;
      have = true;
    }
  }
  velocity_en_mps_ = v;
  have_velocity_ = have;
  // The direction of travel outlives a stop (a car waiting at a light keeps its side of the
  // road); a gap without fixes forgets it.
  if (have && v.norm() >= options_.trench.min_heading_speed_mps) {
    last_heading_en_ = v.normalized();
    have_heading_ = true;
  } else if (!have) {
    have_heading_ = false;
  }
  have_last_fix_ = true;
  last_fix_m_ = fix.position_m;
  last_fix_time_ = fix.time;
}

void PositioningPipeline::annotate_trench(const MeasurementSet& ms, const GpsTime& time, double doy,
                                          Fix& fix) const {
  const TrenchSats& sats = trench_.sats();
  for (SatResult& r : fix.sat_results) {
    for (std::size_t i = 0; i < ms.size(); ++i) {
      if (!(ms[i].sat == r.sat)) continue;
      r.trench_known = true;
      r.trench_class = sats[i].prediction.signal_class;
      r.reflections = sats[i].prediction.reflections;
      r.extra_m = sats[i].prediction.extra_m;
      r.correction_m = sats[i].correction_m;
      r.trench_disputed = sats[i].disputed;
      break;
    }
  }
  // The dropped satellites get their rows too, with residuals at the fix (as RAIM's excluded ones).
  const bool at_fix = fix.has_position();
  AtmosphereSite site;
  if (at_fix) {
    site.receiver = fix.geodetic;
    site.tropo = epoch_wls_.troposphere ? make_tropo_context(fix.geodetic, doy) : TropoContext{};
    site.gps_tow_s = time.tow_s();
    site.bdt_tow_s = bdt_tow_s(site.gps_tow_s);
  }
  const Eigen::Matrix3d rf = ecef_to_enu_rotation(fix.geodetic.lat_rad, fix.geodetic.lon_rad);
  for (std::size_t i = 0; i < ms.size() && fix.sat_results.size() < kMaxSatsPerEpoch; ++i) {
    if (!sats[i].dropped) continue;
    const Measurement& m = ms[i];
    SatResult r;
    r.sat = m.sat;
    r.azimuth_rad = sats[i].azimuth_rad;
    r.elevation_rad = sats[i].elevation_rad;
    r.cn0_dbhz = m.cn0_dbhz;
    r.excluded = true;
    r.trench_dropped = true;
    r.trench_known = true;
    r.trench_class = sats[i].prediction.signal_class;
    r.reflections = sats[i].prediction.reflections;
    r.extra_m = sats[i].prediction.extra_m;
    if (at_fix) {
      const Eigen::Vector3d los = satellite_position_at_reception(m, fix.position_m) - fix.position_m;
      PseudorangeTerms t;
      const AzEl ae = azimuth_elevation(rf, los / los.norm());
      t.azimuth_rad = ae.azimuth_rad;
      t.elevation_rad = ae.elevation_rad;
      model_atmosphere(m, epoch_wls_, site, t);
      r.iono_m = t.iono_m;
      r.tropo_m = t.tropo_m;
      r.sigma_m = std::sqrt(pseudorange_variance_m2(m, epoch_wls_, t.elevation_rad, t.iono_m));
      r.residual_m =
          pseudorange_residual_m(m, los.norm(), fix.clock_m[clock_group(m.sat.system)], t.iono_m, t.tropo_m);
    }
    fix.sat_results.push_back(r);
  }
}

}  // namespace urbantoll::gnss
