// Spp and Raim: weighted least squares, then fault detection and exclusion (chi-square global
// test, exclusion of the largest Baarda normalised residual until the test passes).
#pragma once

#include <memory>
#include <string>

#include "gnss/integrity/raim.hpp"
#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/estimator.hpp"
#include "gnss/solver/wls.hpp"

namespace urbantoll::gnss {

struct WlsFdeOptions {
  bool exclude = true;     // false: plain SPP (no exclusion; the fix is Unchecked)
  int max_exclusions = 8;  // exclusions per epoch at most: each costs a re-solve, and beyond 8 of
                           // ~13 satellites the rest is no longer a majority to trust
  double max_gdop = 30.0;  // no fix above this (RTKLIB's default)
  std::string validate() const;
};

/// A solution after exclusion, with the measurements kept and the global test on them.
struct FdeResult {
  WlsSolution solution;
  MeasurementMask kept;
  GlobalTest test;
  int excluded = 0;
};

/// FDE in place on `r` (a solve_wls result on `r.kept`): while the global test fails with
/// redundancy left, the largest normalised residual is switched off and the set re-solved from the
/// last position; an exclusion whose re-solve fails ends the search.
void exclude_faults(const MeasurementSet& ms, const WlsOptions& wls, double gps_tow_s, double day_of_year,
                    int max_exclusions, const IntegrityThresholds& thresholds, FdeResult& r);

/// solve_wls from `seed_m` on `kept`, then exclude_faults.
FdeResult solve_with_fde(const MeasurementSet& ms, const WlsOptions& wls, double gps_tow_s,
                         double day_of_year, const Eigen::Vector3d& seed_m, MeasurementMask kept,
                         int max_exclusions, const IntegrityThresholds& thresholds);

class WlsFdeEstimator final : public Estimator {
 public:
  /// Throws std::invalid_argument with options.validate()'s message.
  WlsFdeEstimator(WlsFdeOptions options, std::shared_ptr<const IntegrityThresholds> thresholds);
  Estimate estimate(const EpochInput& in, Fix& fix) override;

 private:
  WlsFdeOptions options_;
  std::shared_ptr<const IntegrityThresholds> thresholds_;
};

}  // namespace urbantoll::gnss
