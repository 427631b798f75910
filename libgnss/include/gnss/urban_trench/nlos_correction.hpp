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
  /// NLOS ranges of more reflections are not corrected. On the simulated Grands Boulevards
  /// (true sections, true position) the trench's extra path is right (within 5 m) for 19 in 20
  /// 1-reflection predictions, 3 in 4 of 2-reflection and 1 in 15 of 3-reflection ones (a shorter
  /// path off another building arrives); a wrong correction costs more than a right one gains
  /// (docs/results/urban-trench.md: track + mixed 2.64 m with 1, 3.55 m with 2).
  int max_reflections = 1;
  /// correct, fill all: the NLOS ranges it does not correct (too many reflections, predicted
  /// blocked yet tracked: the model is wrong there) stay in as measured, weighted by the receiver's
  /// law as all-SV weights them; false: dropped (as the paper's mixed solver drops them).
  bool keep_uncorrectable = true;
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
  /// A signal predicted NLOS or blocked whose C/N0 is within this of the line-of-sight law at its
  /// elevation is disputed: kept as LOS and uncorrected (the trench's endless walls are not there
  /// at junctions and gaps between buildings). One reflection costs 6-7 dB or more (brick, glass,
  /// polarization) while LOS C/N0 scatters by 2-3 dB: 4 dB separates them. 0 = off.
  double cn0_los_margin_db = 4.0;
  /// Rise of the LOS C/N0 from the horizon to the zenith, per unit sin(el): a car roof patch
  /// antenna's gain pattern (the simulator's default 15 dB, the Hong Kong u-blox 16 dB).
  double cn0_elevation_slope_db = 15.0;
  /// Sigma of a corrected range at the reference C/N0; it grows as 10^((ref - C/N0) / 20) like
  /// the DLL's thermal noise (1/sqrt(C/N0)), not like the weighting law of uncorrected ranges,
  /// which must also cover an unknown NLOS bias the correction has removed.
  double corrected_sigma_at_ref_m = 1.5;
  /// exclude / correct: the LOS predictions (not disputed, not near a wall top) get that law too.
  /// The receiver's weighting law (exponential in C/N0) also covers the unknown NLOS bias of a
  /// weak signal; where the trench has decided the class, that bias is gone or corrected, and
  /// the law's sigmas (7 m at 45 dB-Hz) would blind RAIM to a wrong correction.
  bool trench_weights = true;

  std::string validate() const;  // empty when usable
};

/// One satellite as the trench sees it (aligned with the input measurement set).
struct TrenchSat {
  SignalPrediction prediction;
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  double sin_beta = 0.0, cos_el = 1.0;  // filled by classify_satellites (the policy reuses them)
  double correction_m = 0.0;            // subtracted from the range (Correct)
  double added_variance_m2 = 0.0;       // added to the range's variance
  double bias_bound_m = 0.0;            // what the trench protection level allows this range
  bool dropped = false;                 // not given to the estimator
  bool disputed = false;                // predicted NLOS/blocked, but as strong as a direct signal
  bool as_measured = false;             // NLOS/blocked kept uncorrected (keep_uncorrectable)
};
using TrenchSats = StaticVector<TrenchSat, kMaxSatsPerEpoch>;

/// Classifies `sats` (azimuth/elevation filled in) against `section` at lateral position P.
void classify_satellites(const StreetSection& section, double lateral_p, TrenchSats& sats);

/// What the receiver's signals say this epoch, beside the geometry.
struct SignalLevels {
  bool los_law_known = false;
  double los_offset_dbhz = 0.0;  // LOS C/N0 = offset + cn0_elevation_slope_db * sin(el)
  double cn0_ref_dbhz = 40.0;    // the weighting's reference C/N0 (corrected ranges' sigma)
};

/// Applies the policy: fills `out` (the set the estimator sees) from `in`, corrected and weighted,
/// and marks sats[i].dropped / disputed / correction_m / added_variance_m2 / bias_bound_m.
/// UntilSolvable stops at 3 + the receiver clocks of the set.
void apply_nlos_policy(const NlosCorrectionOptions& o, const StreetSection& section, double lateral_p,
                       const SignalLevels& levels, const MeasurementSet& in, TrenchSats& sats,
                       MeasurementSet& out);

}  // namespace urbantoll::gnss
