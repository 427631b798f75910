// Single-epoch weighted least squares: Gauss-Newton on position and one receiver clock per
// constellation, on the shared pseudorange model (measurement_model.hpp), with DOPs.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "gnss/integrity/linear_system.hpp"
#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls_options.hpp"

namespace urbantoll::gnss {

/// Per-measurement detail of a solution.
struct MeasurementResult {
  bool used = false;  // took part in the final solution
  bool below_mask = false;
  double azimuth_rad = 0.0;
  double elevation_rad = 0.0;
  double residual_m = 0.0;  // observed - modelled, at the final estimate
  double sigma_m = 0.0;     // a-priori standard deviation used for the weight
  double iono_m = 0.0;
  double tropo_m = 0.0;
};
using MeasurementResults = StaticVector<MeasurementResult, kMaxSatsPerEpoch>;
using MeasurementMask = StaticVector<bool, kMaxSatsPerEpoch>;

struct Dops {
  double gdop = 0, pdop = 0, hdop = 0, vdop = 0;
};

/// How the Gauss-Newton iteration ended.
enum class WlsTermination : std::uint8_t {
  Converged,
  TooFewMeasurements,  // fewer measurements above the mask than unknowns
  SingularGeometry,    // normal matrix not positive definite, or a non-finite step or DOP
  NoConvergence,       // still moving after max_iterations
};
const char* to_string(WlsTermination t);

/// The part of a solution that later stages keep (what a filter starts from, the next seed).
struct PositionSolution {
  bool valid = false;  // converged with enough measurements and a finite geometry
  Eigen::Vector3d position_m{0, 0, 0};
  std::array<double, kSystemCount> clock_m{};  // receiver clock (c*dt) per system; 0 if unused
  std::uint32_t clock_systems = 0;             // bit mask of systems with a clock unknown
  Eigen::Matrix3d position_cov_enu = Eigen::Matrix3d::Zero();  // a-priori-weighted covariance, ENU
};

/// The solution: its position part, and the final linear system (rows = used measurements, input
/// order) that integrity monitoring works on.
struct WlsSolution : LinearSystem, PositionSolution {
  WlsTermination termination = WlsTermination::NoConvergence;
  int iterations = 0;
  Dops dops;
  MeasurementResults results;  // aligned with the input set
};

/// Solves for the receiver position. `enabled` (optional, same size as `ms`) switches measurements
/// off (exclusion). `initial` is a starting position (zero vector = start at the Earth's centre).
/// `gps_tow_s` and `day_of_year` feed the atmosphere models. Allocation-free.
WlsSolution solve_wls(const MeasurementSet& ms, const WlsOptions& options, double gps_tow_s,
                      double day_of_year, const Eigen::Vector3d& initial,
                      const MeasurementMask* enabled = nullptr);

}  // namespace urbantoll::gnss
