// A road-constrained solution made the epoch's fix: position, clocks, status from its own
// consistency test, per-satellite residuals (as a single-epoch estimator would have left them).
#pragma once

#include "gnss/integrity/thresholds.hpp"
#include "gnss/map_aided/road_solution.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/measurement.hpp"

namespace urbantoll::gnss {

/// Overwrites `fix`'s position, clocks, status, protection levels and the residuals of its
/// satellites with `sol`'s (`ms`: the set `sol` was solved on, before any trench). Satellite rows
/// are added when the estimator left none (too few satellites for it). Satellites above
/// `elevation_mask_rad` the solution did not use (the trench dropped them) count as excluded.
void adopt_road_solution(const RoadSolution& sol, const MeasurementSet& ms,
                         const IntegrityThresholds& thresholds, double elevation_mask_rad, Fix& fix);

/// Applies the decoder's revised decision to the fix it concerns (same time): segment, along,
/// lateral; a fix positioned by a road solution also moves to the revised candidate's solution
/// when the segment changed. Returns false (nothing done) when `rev` is not for this fix.
bool apply_road_revision(const RoadRevision& rev, Fix& fix);

}  // namespace urbantoll::gnss
