// What the positioning pipeline gives for one epoch: position, status with its reason, integrity
// (test and protection levels) and the per-satellite table (like RTKLIB's solution status).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "gnss/frames/frames.hpp"
#include "gnss/map_aided/road_match.hpp"
#include "gnss/solver/wls.hpp"
#include "gnss/time/gnss_time.hpp"
#include "gnss/urban_trench/trench_stage.hpp"
#include "gnss/urban_trench/visibility_mask.hpp"

namespace urbantoll::gnss {

enum class SolveMode {
  Spp,     // all-satellite weighted least squares, no exclusion
  Raim,    // chi-square test, iterative exclusion of the largest normalised residual
  Robust,  // consensus search over satellite subsets + robust reweighting, then RAIM on the inliers
  Track,   // Doppler-aided robust tracking filter over epochs, started and watched by Robust fixes
};
const char* to_string(SolveMode m);
SolveMode solve_mode_from_string(const std::string& s);  // throws std::invalid_argument

enum class FixStatus : std::uint8_t {
  None,       // no position (too few satellites, no convergence, bad geometry): see FixReason
  Unchecked,  // position without integrity check (SPP mode, or no redundancy)
  Valid,      // global test passed with every used satellite
  Excluded,   // global test passed after excluding satellites
  Failed,     // global test still fails: position given, not to be trusted
  Rejected,   // epoch refused before solving: duplicate or older than the previous epoch
};
const char* to_string(FixStatus s);

/// Why a fix has the status it has (Ok for Unchecked/Valid/Excluded).
enum class FixReason : std::uint8_t {
  Ok,
  NoMeasurements,    // no observation of the epoch was usable (and none lacked an ephemeris)
  NoEphemeris,       // too few satellites, and some had no valid broadcast ephemeris
  TooFewSatellites,  // fewer usable satellites above the mask than unknowns
  SingularGeometry,  // the normal equations could not be solved
  NoConvergence,     // Gauss-Newton still moving after the iteration limit
  WeakGeometry,      // GDOP above the configured limit
  IntegrityFailed,   // consistency test failed (status Failed)
  DuplicateEpoch,    // same time as the previous epoch (status Rejected)
  EpochOutOfOrder,   // older than the previous epoch (status Rejected)
};
const char* to_string(FixReason r);  // a readable sentence fragment

/// Per-satellite outcome of one epoch (for residual analysis, like RTKLIB's solution status).
struct SatResult {
  SatId sat;
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  double cn0_dbhz = 0.0;
  double residual_m = 0.0;  // observed - modelled at the fix (also for excluded satellites)
  double sigma_m = 0.0;
  double iono_m = 0.0, tropo_m = 0.0;
  bool used = false;
  bool excluded = false;  // removed by RAIM / the consensus search, or dropped by the trench
  // Urban Trench prediction at the prior position (trench_known: the epoch had a section).
  bool trench_known = false;
  SignalClass trench_class = SignalClass::Los;
  int reflections = 0;
  double extra_m = 0.0;       // predicted extra path
  double correction_m = 0.0;  // subtracted from the range (0: uncorrected or dropped)
  bool trench_dropped = false;
  bool trench_disputed = false;  // predicted NLOS/blocked, kept as LOS: its C/N0 is a direct signal's
};

struct Fix {
  GpsTime time;
  double stamp_s = 0.0;
  bool gps_time_valid = true;
  FixStatus status = FixStatus::None;
  FixReason reason = FixReason::Ok;
  SolveMode mode = SolveMode::Spp;
  Eigen::Vector3d position_m{0, 0, 0};
  Eigen::Vector3d velocity_mps{0, 0, 0};  // Track mode only (zero otherwise)
  Geodetic geodetic;
  std::array<double, kSystemCount> clock_m{};
  int satellites_in = 0;      // observations in the epoch
  int satellites_usable = 0;  // with ephemeris and a sane range
  int satellites_used = 0;
  int excluded = 0;
  StaticVector<SatId, kMaxSatsPerEpoch> excluded_sats;
  Dops dops;
  double hpl_m = 0.0, vpl_m = 0.0;  // 0 with status None/Unchecked
  double test_statistic = 0.0, test_threshold = 0.0;
  int iterations = 0;
  StaticVector<SatResult, kMaxSatsPerEpoch> sat_results;  // usable satellites, in input order
  TrenchSummary trench;        // what the Urban Trench stage did (state Off without sections)
  RoadMatch road;              // what map-aided positioning did (state Off without roads)
  RoadRevision road_revision;  // the decoder's revised segment for the epoch its lag back, if any

  bool has_position() const { return status != FixStatus::None && status != FixStatus::Rejected; }
};

/// Day of year (1-based, fractional) of a GPS time, for seasonal models.
double day_of_year(const GpsTime& t);

}  // namespace urbantoll::gnss
