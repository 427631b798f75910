// The integrity stage of single-epoch estimates: GDOP screening, status from the global test,
// slope-method protection levels, and the per-satellite table of the fix.
#pragma once

#include "gnss/integrity/raim.hpp"
#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/wls.hpp"

namespace urbantoll::gnss {

struct SnapshotIntegrity {
  bool monitored = true;   // false: SPP, status Unchecked whatever the test says
  double max_gdop = 30.0;  // no fix above this (RTKLIB's default)
};

/// Fills the default-constructed `fix` from solution `sol` on `ms` with measurements `kept`
/// (false = excluded) and global test `test`. The fix's mode is left to the caller.
void snapshot_fix(const MeasurementSet& ms, const GpsTime& time, const WlsSolution& sol,
                  const MeasurementMask& kept, const GlobalTest& test, const SnapshotIntegrity& rules,
                  const IntegrityThresholds& thresholds, Fix& fix);

/// Why `sol` gave no position (for a solution that is not valid).
FixReason no_fix_reason(const MeasurementSet& ms, const WlsSolution& sol);

/// A mask with every one of `n` measurements on.
MeasurementMask all_measurements(std::size_t n);

}  // namespace urbantoll::gnss
