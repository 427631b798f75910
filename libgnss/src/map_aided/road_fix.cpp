#include "gnss/map_aided/road_fix.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

#include "gnss/frames/frames.hpp"

namespace urbantoll::gnss {
namespace {

void add_missing_rows(const MeasurementSet& ms, Fix& fix) {
  if (!fix.sat_results.empty()) return;
  for (const Measurement& m : ms) {
    SatResult r;
    r.sat = m.sat;
    r.cn0_dbhz = m.cn0_dbhz;
    const AzEl ae = azimuth_elevation(fix.position_m, fix.geodetic, m.sat_position_m);
    r.azimuth_rad = ae.azimuth_rad;
    r.elevation_rad = ae.elevation_rad;
    fix.sat_results.push_back(r);
  }
}

void set_residuals(const RoadSolution& sol, const MeasurementSet& ms, Fix& fix) {
  for (SatResult& r : fix.sat_results) r.used = false;
  for (std::size_t k = 0; k < sol.residual_m.size(); ++k) {
    const SatId sat = ms[sol.input_index[k]].sat;
    for (SatResult& r : fix.sat_results)
      if (r.sat == sat) {
        r.residual_m = sol.residual_m[k];
        r.used = true;
        r.excluded = false;
        break;
      }
  }
}

}  // namespace

void adopt_road_solution(const RoadSolution& sol, const MeasurementSet& ms,
                         const IntegrityThresholds& thresholds, double elevation_mask_rad, Fix& fix) {
  fix.position_m = sol.position_m;
  fix.geodetic = ecef_to_geodetic(sol.position_m);
  fix.clock_m = sol.clock_m;
  fix.satellites_used = sol.rows;
  fix.reason = FixReason::Ok;
  fix.hpl_m = fix.vpl_m = 0.0;
  add_missing_rows(ms, fix);
  set_residuals(sol, ms, fix);
  fix.excluded_sats.clear();
  for (const SatResult& r : fix.sat_results)
    if (!r.used && r.elevation_rad >= elevation_mask_rad) fix.excluded_sats.push_back(r.sat);
  fix.excluded = static_cast<int>(fix.excluded_sats.size());
  if (sol.dof < 1) {
    fix.status = FixStatus::Unchecked;
    fix.test_statistic = fix.test_threshold = 0.0;
    return;
  }
  fix.test_statistic = sol.weighted_sse;
  fix.test_threshold = thresholds.detection_threshold(std::min(sol.dof, static_cast<int>(kMaxSatsPerEpoch)));
  if (fix.test_statistic > fix.test_threshold) {
    fix.status = FixStatus::Failed;
    fix.reason = FixReason::IntegrityFailed;
    return;
  }
  fix.status = fix.excluded > 0 ? FixStatus::Excluded : FixStatus::Valid;
  // Fault-free protection levels from the constrained covariance (no slope term: the road
  // constraint is not a satellite a fault could hide in).
  const Eigen::Matrix2d h = sol.position_cov_enu.topLeftCorner<2, 2>();
  const double major = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(h).eigenvalues().maxCoeff();
  fix.hpl_m = thresholds.horizontal_multiplier() * std::sqrt(std::max(major, 0.0));
  fix.vpl_m = thresholds.vertical_multiplier() * std::sqrt(std::max(sol.position_cov_enu(2, 2), 0.0));
}

bool apply_road_revision(const RoadRevision& rev, Fix& fix) {
  // 1 ms: fixes are at least 10 ms apart (100 Hz), times exact in the GPS week's seconds.
  const double t = fix.time.week() * 604800.0 + fix.time.tow_s();
  if (!rev.valid || std::fabs(t - rev.time_s) > 1e-3 || !fix.has_position()) return false;
  const bool moved = fix.road.state != RoadState::Matched || fix.road.key != rev.key;
  if (moved && fix.road.road_solution) {
    fix.position_m = rev.position_m;
    fix.geodetic = ecef_to_geodetic(rev.position_m);
  }
  fix.road.state = RoadState::Matched;
  fix.road.key = rev.key;
  fix.road.along_m = rev.along_m;
  fix.road.lateral_m = rev.lateral_m;
  return true;
}

}  // namespace urbantoll::gnss
