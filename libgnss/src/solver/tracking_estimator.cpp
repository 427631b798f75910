#include "gnss/solver/tracking_estimator.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "gnss/frames/frames.hpp"

namespace urbantoll::gnss {

std::string TrackingEstimatorOptions::validate() const {
  if (const std::string e = filter.validate(); !e.empty()) return e;
  if (!(divergence_m > 0.0)) return "tracking: divergence_m must be > 0";
  if (divergence_epochs < 1) return "tracking: divergence_epochs must be >= 1";
  if (!(start_extra_sigma_m >= 0.0)) return "tracking: start_extra_sigma_m must be >= 0";
  return {};
}

TrackingEstimator::TrackingEstimator(TrackingEstimatorOptions options,
                                     std::unique_ptr<Estimator> single_epoch,
                                     std::shared_ptr<const IntegrityThresholds> thresholds)
    : options_(options),
      single_epoch_(std::move(single_epoch)),
      thresholds_(std::move(thresholds)),
      filter_(options.filter) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!single_epoch_) throw std::invalid_argument("TrackingEstimator needs a single-epoch estimator");
  if (!thresholds_) throw std::invalid_argument("TrackingEstimator needs integrity thresholds");
}

void TrackingEstimator::start(const PositionSolution& single, const GpsTime& t, bool trusted) {
  divergent_epochs_ = 0;
  if (!trusted) {
    filter_.reset();
    return;
  }
  const Geodetic g = ecef_to_geodetic(single.position_m);
  const Eigen::Matrix3d r = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  Eigen::Matrix3d cov = r.transpose() * single.position_cov_enu * r;
  cov += Eigen::Matrix3d::Identity() * (options_.start_extra_sigma_m * options_.start_extra_sigma_m);
  filter_.initialize(t, single, cov);
}

// Watchdog: a filter that drifted away from trusted single-epoch fixes is restarted.
bool TrackingEstimator::diverged(const PositionSolution& single, const Fix& single_fix, bool trusted) {
  if (!trusted || single_fix.excluded != 0) return false;
  const Eigen::Vector3d d = ecef_to_enu(filter_.position_m(), single.position_m);
  const double limit = std::max(options_.divergence_m, single_fix.hpl_m);
  divergent_epochs_ = std::hypot(d.x(), d.y()) > limit ? divergent_epochs_ + 1 : 0;
  return divergent_epochs_ >= options_.divergence_epochs;
}

// The single-epoch fix becomes the filter's: position, velocity, clocks, acceptance, integrity.
void TrackingEstimator::apply_filter(const MeasurementSet& ms, const TrackingUpdate& u, Fix& fix) const {
  take_position(fix);
  fix.satellites_used = u.pseudoranges_accepted;
  fix.excluded_sats.clear();
  for (int i = 0; i < static_cast<int>(ms.size()); ++i) {
    if (!u.accepted[i] && !models_[i].below_mask) fix.excluded_sats.push_back(ms[i].sat);
    if (i < static_cast<int>(fix.sat_results.size())) {
      fix.sat_results[i].excluded = !u.accepted[i];
      fix.sat_results[i].used = u.accepted[i];
    }
  }
  fix.excluded = static_cast<int>(fix.excluded_sats.size());
  fix.test_statistic = u.test_statistic;
  fix.test_threshold = u.test_threshold;
  if (u.consistent) {
    fix.status = fix.excluded > 0 ? FixStatus::Excluded : FixStatus::Valid;
    fix.reason = FixReason::Ok;
    fix.hpl_m = u.hpl_m;
    fix.vpl_m = u.vpl_m;
  } else {
    fix.status = FixStatus::Failed;
    fix.reason = FixReason::IntegrityFailed;
    fix.hpl_m = fix.vpl_m = 0.0;
  }
}

Estimate TrackingEstimator::estimate(const EpochInput& in, Fix& fix) {
  updated_ = false;
  EpochInput single_in = in;
  single_in.reference_models = &models_;
  const Estimate e = single_epoch_->estimate(single_in, fix);
  const bool trusted = fix.status == FixStatus::Valid || fix.status == FixStatus::Excluded;
  // Nothing usable this epoch (the all-satellite solution failed, so did the single-epoch one):
  // the filter cannot be updated; it restarts after the gap.
  if (!e.single_epoch.valid) return e;
  if (!filter_.initialized()) {
    start(e.single_epoch, in.time, trusted);
    return e;
  }
  const TrackingUpdate u = filter_.update(in.time, in.measurements, models_, in.wls, *thresholds_);
  if (!u.ok || diverged(e.single_epoch, fix, trusted)) {
    start(e.single_epoch, in.time, trusted);
    return e;
  }
  apply_filter(in.measurements, u, fix);
  updated_ = true;
  return e;
}

void TrackingEstimator::take_position(Fix& fix) const {
  fix.position_m = filter_.position_m();
  fix.velocity_mps = filter_.velocity_mps();
  fix.geodetic = ecef_to_geodetic(fix.position_m);
  for (int g = 0; g < kSystemCount; ++g) fix.clock_m[g] = filter_.clock_m(g);
}

bool TrackingEstimator::apply_road(const EpochInput& in, const RoadConstraint& road,
                                   const MeasurementResults& models, Fix& fix) {
  if (updated_) {
    filter_.constrain(road);
    take_position(fix);
    return true;
  }
  if (!filter_.initialized()) return false;
  models_ = models;
  road_aided(in, road, fix);
  return updated_;
}

// Too few satellites for a single-epoch fix, but the road is known: the filter updates with what
// there is and the road plane; the fix is unchecked below 4 accepted pseudoranges.
void TrackingEstimator::road_aided(const EpochInput& in, const RoadConstraint& road, Fix& fix) {
  const TrackingUpdate u = filter_.update(in.time, in.measurements, models_, in.wls, *thresholds_);
  if (!u.ok) return;
  filter_.constrain(road);
  if (fix.sat_results.empty())
    for (std::size_t i = 0; i < in.measurements.size(); ++i) {
      SatResult r;
      r.sat = in.measurements[i].sat;
      r.cn0_dbhz = in.measurements[i].cn0_dbhz;
      r.azimuth_rad = models_[i].azimuth_rad;
      r.elevation_rad = models_[i].elevation_rad;
      r.sigma_m = models_[i].sigma_m;
      fix.sat_results.push_back(r);
    }
  apply_filter(in.measurements, u, fix);
  updated_ = true;
  if (u.pseudoranges_accepted < 4) {
    fix.status = FixStatus::Unchecked;
    fix.reason = FixReason::Ok;
    fix.hpl_m = fix.vpl_m = 0.0;
  }
}

}  // namespace urbantoll::gnss
