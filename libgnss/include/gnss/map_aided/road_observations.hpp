// The epoch's pseudoranges reduced once for the whole road cache: satellites at reception in the
// local tangent frame, ranges freed of atmosphere, weights; every candidate reuses them.
#pragma once

#include <Eigen/Core>

#include "gnss/core/static_vector.hpp"
#include "gnss/map_aided/road_plane.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls.hpp"
#include "gnss/solver/wls_options.hpp"
#include "gnss/urban_trench/nlos_correction.hpp"

namespace urbantoll::gnss {

/// One pseudorange, modelled at the prior: observed = |sat_enu - p| + clock + noise.
struct RoadObservation {
  int index = 0;                     // in the input measurement set
  Eigen::Vector3d sat_enu{0, 0, 0};  // satellite at reception (Sagnac at the prior), local frame
  double range_m = 0.0;              // pseudorange minus ionosphere and troposphere (and trench correction)
  double sigma_m = 1.0;              // a-priori standard deviation
  double azimuth_rad = 0.0, elevation_rad = 0.0, iono_m = 0.0, tropo_m = 0.0;
  int clock_group = 0;
};
using RoadObservations = StaticVector<RoadObservation, kMaxSatsPerEpoch>;

/// Models every measurement of `ms` at `prior_m` (ECEF); those below the elevation mask are left
/// out. Candidates lie within tens of metres of the prior: the directions, atmosphere and weights
/// evaluated there differ from their values at the candidate by far less than the noise.
void build_road_observations(const MeasurementSet& ms, const WlsOptions& wls, double gps_tow_s,
                             double day_of_year, const Eigen::Vector3d& prior_m,
                             const LocalTangentFrame& frame, RoadObservations& out);

/// `base` as the Urban Trench leaves it for one candidate: `sats` (aligned with the input set)
/// says which ranges are dropped and what is subtracted; `trench_set` is the set the trench gave
/// (its sigma overrides set the weights).
void apply_trench_to_observations(const RoadObservations& base, const TrenchSats& sats,
                                  const MeasurementSet& trench_set, const WlsOptions& wls,
                                  RoadObservations& out);

/// The per-measurement models (direction, atmosphere, sigma) of `set` (the input set, or a
/// subset of it in its order) from `obs`, aligned with `set`; measurements `obs` left out (below
/// the mask) are marked below_mask. What the tracking filter updates with when no single-epoch
/// solution gave it its models (too few satellites for one).
void road_models(const RoadObservations& obs, const MeasurementSet& input, const MeasurementSet& set,
                 MeasurementResults& out);

}  // namespace urbantoll::gnss
