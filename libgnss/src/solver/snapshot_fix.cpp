#include "gnss/solver/snapshot_fix.hpp"

namespace urbantoll::gnss {

MeasurementMask all_measurements(std::size_t n) {
  MeasurementMask m;
  m.resize(n);
  for (auto& b : m) b = true;
  return m;
}

FixReason no_fix_reason(const MeasurementSet& ms, const WlsSolution& sol) {
  switch (sol.termination) {
    case WlsTermination::TooFewMeasurements:
      return ms.empty() ? FixReason::NoMeasurements : FixReason::TooFewSatellites;
    case WlsTermination::NoConvergence:
      return FixReason::NoConvergence;
    case WlsTermination::Converged:
    case WlsTermination::SingularGeometry:
      break;
  }
  return FixReason::SingularGeometry;
}

namespace {

void fill_sat_results(const MeasurementSet& ms, const WlsSolution& sol, const MeasurementMask& kept,
                      Fix& fix) {
  for (int i = 0; i < static_cast<int>(ms.size()); ++i) {
    if (!kept[i]) fix.excluded_sats.push_back(ms[i].sat);
  }
  fix.excluded = static_cast<int>(fix.excluded_sats.size());
  for (int i = 0; i < static_cast<int>(ms.size()); ++i) {
    const MeasurementResult& r = sol.results[i];
    SatResult sr;
    sr.sat = ms[i].sat;
    sr.azimuth_rad = r.azimuth_rad;
    sr.elevation_rad = r.elevation_rad;
    sr.cn0_dbhz = ms[i].cn0_dbhz;
    sr.sigma_m = r.sigma_m;
    sr.iono_m = r.iono_m;
    sr.tropo_m = r.tropo_m;
    sr.used = r.used;
    sr.excluded = !kept[i];
    sr.residual_m = r.residual_m;
    fix.sat_results.push_back(sr);
  }
}

}  // namespace

void snapshot_fix(const MeasurementSet& ms, const GpsTime& time, const WlsSolution& sol,
                  const MeasurementMask& kept, const GlobalTest& test, const SnapshotIntegrity& rules,
                  const IntegrityThresholds& thresholds, Fix& fix) {
  fix.time = time;
  fix.stamp_s = time.tow_s();
  fix.satellites_in = static_cast<int>(ms.size());
  fix.satellites_usable = static_cast<int>(ms.size());
  fix.iterations = sol.iterations;
  if (!sol.valid || sol.dops.gdop > rules.max_gdop) {
    fix.status = FixStatus::None;
    fix.reason = sol.valid ? FixReason::WeakGeometry : no_fix_reason(ms, sol);
    return;
  }
  fix.position_m = sol.position_m;
  fix.geodetic = ecef_to_geodetic(sol.position_m);
  fix.clock_m = sol.clock_m;
  fix.dops = sol.dops;
  fix.satellites_used = sol.used;
  fix.test_statistic = test.statistic;
  fix.test_threshold = test.threshold;
  fill_sat_results(ms, sol, kept, fix);
  if (!rules.monitored || test.dof <= 0) {
    fix.status = FixStatus::Unchecked;
  } else if (test.passed) {
    fix.status = fix.excluded > 0 ? FixStatus::Excluded : FixStatus::Valid;
    const ProtectionLevels pl = slope_protection_levels(sol, test, thresholds);
    fix.hpl_m = pl.hpl_m;
    fix.vpl_m = pl.vpl_m;
  } else {
    fix.status = FixStatus::Failed;
    fix.reason = FixReason::IntegrityFailed;
  }
}

}  // namespace urbantoll::gnss
