#include "gnss/solver/wls_fde_estimator.hpp"

#include <stdexcept>

#include "gnss/solver/snapshot_fix.hpp"

namespace urbantoll::gnss {

std::string WlsFdeOptions::validate() const {
  if (max_exclusions < 0) return "max_exclusions must be >= 0 (got " + std::to_string(max_exclusions) + ")";
  if (!(max_gdop > 0.0)) return "max_gdop must be > 0";
  return {};
}

void exclude_faults(const MeasurementSet& ms, const WlsOptions& wls, double tow, double doy,
                    int max_exclusions, const IntegrityThresholds& thresholds, FdeResult& r) {
  if (!r.solution.valid) return;
  r.test = global_test(r.solution, thresholds);
  while (!r.test.passed && r.test.dof >= 2 && r.excluded < max_exclusions) {
    const auto w = normalized_residuals(r.solution);
    int worst = 0;
    for (int row = 1; row < static_cast<int>(w.size()); ++row)
      if (w[row] > w[worst]) worst = row;
    MeasurementMask trial = r.kept;
    trial[r.solution.row_index[worst]] = false;
    WlsSolution next = solve_wls(ms, wls, tow, doy, r.solution.position_m, &trial);
    if (!next.valid) break;
    r.kept = trial;
    r.solution = next;
    ++r.excluded;
    r.test = global_test(r.solution, thresholds);
  }
}

FdeResult solve_with_fde(const MeasurementSet& ms, const WlsOptions& wls, double tow, double doy,
                         const Eigen::Vector3d& seed_m, MeasurementMask kept, int max_exclusions,
                         const IntegrityThresholds& thresholds) {
  FdeResult r{solve_wls(ms, wls, tow, doy, seed_m, &kept), kept, GlobalTest{}, 0};
  exclude_faults(ms, wls, tow, doy, max_exclusions, thresholds, r);
  return r;
}

WlsFdeEstimator::WlsFdeEstimator(WlsFdeOptions options, std::shared_ptr<const IntegrityThresholds> thresholds)
    : options_(options), thresholds_(std::move(thresholds)) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!thresholds_) throw std::invalid_argument("WlsFdeEstimator needs integrity thresholds");
}

Estimate WlsFdeEstimator::estimate(const EpochInput& in, Fix& fix) {
  const MeasurementSet& ms = in.measurements;
  const double tow = in.time.tow_s();
  const MeasurementMask all = all_measurements(ms.size());
  FdeResult r{solve_wls(ms, in.wls, tow, in.day_of_year, in.seed_m, &all), all, GlobalTest{}, 0};
  if (in.reference_models) *in.reference_models = r.solution.results;
  exclude_faults(ms, in.wls, tow, in.day_of_year, options_.exclude ? options_.max_exclusions : 0,
                 *thresholds_, r);
  snapshot_fix(ms, in.time, r.solution, r.kept, r.test, {options_.exclude, options_.max_gdop}, *thresholds_,
               fix);
  return Estimate{r.solution, fix.has_position()};
}

}  // namespace urbantoll::gnss
