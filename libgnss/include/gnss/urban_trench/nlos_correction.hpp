// What the Urban Trench does with its predictions: keep every range, drop the NLOS ones (the
// paper's LOS-only solver), or correct them by the predicted extra path (its mixed solver).
#pragma once

#include <cstdint>
#include <string>

#include "gnss/core/static_vector.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/urban_trench/visibility_mask.hpp"

namespace urbantoll::gnss {

enum class NlosPolicy : std::uint8_t {
  Keep,     // classify and report only
  Exclude,  // LOS-only: NLOS and blocked ranges are dropped (solve when enough LOS remain)
  Correct,  // mixed: NLOS ranges corrected by the extra path and weighted by its uncertainty
};
const char* to_string(NlosPolicy p);
NlosPolicy nlos_policy_from_string(const std::string& s);  // keep|exclude|correct; throws otherwise

/// Which corrected NLOS ranges the mixed solver brings in, always in the paper's order (§4.1):
/// 1 reflection before 2 before 3, the highest elevation first within each.
enum class MixedFill : std::uint8_t {
  UntilSolvable,  // the paper: only as many as needed to reach the unknowns' count
  All,            // every corrected range, each weighted by its correction's uncertainty
};
const char* to_string(MixedFill f);
MixedFill mixed_fill_from_string(const std::string& s);  // until-solvable|all

struct NlosCorrectionOptions {
  NlosPolicy policy = NlosPolicy::Correct;
  MixedFill fill = MixedFill::All;
  int max_reflections = kMaxTrenchReflections;  // corrected ranges of more reflections are dropped
  /// Standard deviation of a corrected range beyond the geometry's: real walls are not the
  /// trench's ideal planes (balconies, recesses, gaps); 2 m is the order of the simulator's
  /// facade roughness plus the DLL's multipath on a reflected path.
  double correction_sigma_m = 2.0;
  /// and a share of the correction itself (the model's relative error grows with the path).
  double correction_sigma_fraction = 0.15;
  /// A LOS prediction within this many sigmas (of the critical elevation, from the section's
  /// W/H/P uncertainty) of the wall top is uncertain: its range gets the NLOS path's error as
  /// extra variance, weighted by the chance that it is in fact blocked.
  double class_margin_sigmas = 2.0;

  std::string validate() const;  // empty when usable
};

/// One satellite as the trench sees it (aligned with the input measurement set).
struct TrenchSat {
  SignalPrediction prediction;
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  double correction_m = 0.0;       // subtracted from the range (Correct)
  double added_variance_m2 = 0.0;  // added to the range's variance
  double bias_bound_m = 0.0;       // what the trench protection level allows this range
  bool dropped = false;            // not given to the estimator
};
using TrenchSats = StaticVector<TrenchSat, kMaxSatsPerEpoch>;

/// Classifies `sats` (azimuth/elevation filled in) against `section` at lateral position P.
void classify_satellites(const StreetSection& section, double lateral_p, TrenchSats& sats);

/// Applies the policy: fills `out` (the set the estimator sees) from `in`, corrected and weighted,
/// and marks sats[i].dropped / correction_m / added_variance_m2 / bias_bound_m.
/// `unknowns` = 3 + the receiver clocks the set needs (UntilSolvable's target).
void apply_nlos_policy(const NlosCorrectionOptions& o, const StreetSection& section, double lateral_p,
                       const MeasurementSet& in, TrenchSats& sats, MeasurementSet& out);

}  // namespace urbantoll::gnss
