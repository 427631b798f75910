// What a road-constrained least-squares solve gives for one candidate segment, and the shared
// Gauss-Newton core behind unknown elimination and plane fusion (position = p0 + B theta).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

#include "gnss/core/sat_id.hpp"
#include "gnss/core/static_vector.hpp"
#include "gnss/map_aided/road_observations.hpp"
#include "gnss/map_aided/road_plane.hpp"

namespace urbantoll::gnss {

enum class RoadMethod : std::uint8_t {
  UnknownElimination,  // §3.4: along-road coordinate, height, clocks (3 satellites suffice)
  PlaneFusion,         // §3.5: full position and clocks, the road plane as one more observation
};
const char* to_string(RoadMethod m);
RoadMethod road_method_from_string(const std::string& s);  // elimination|fusion; throws otherwise

struct RoadSolution {
  bool valid = false;                     // converged with at least as many rows as unknowns
  Eigen::Vector3d position_enu{0, 0, 0};  // in the epoch's local tangent frame
  Eigen::Vector3d position_m{0, 0, 0};    // ECEF
  RoadProjection on_road;                 // where the solution lies on its plane
  std::array<double, kSystemCount> clock_m{};
  std::uint32_t clock_systems = 0;
  int rows = 0;      // pseudoranges used (the plane row not counted)
  int unknowns = 0;  // position parameters + clocks
  int dof = 0;       // rows (+ plane row) - unknowns
  int iterations = 0;
  double weighted_sse = 0.0;                          // pseudoranges and plane row
  StaticVector<double, kMaxSatsPerEpoch> residual_m;  // aligned with the observations
  StaticVector<int, kMaxSatsPerEpoch> input_index;    // each residual's measurement in the input set
  Eigen::Matrix3d position_cov_enu = Eigen::Matrix3d::Zero();
};

/// A position known beforehand (a filter's prediction), observed with these horizontal / vertical
/// sigmas (0: none). It steadies a solution whose satellites leave the along-road coordinate or
/// the height poorly determined (3 satellites along one street); it enters neither the weighted
/// sum of squares nor the degrees of freedom (it is no measurement of this epoch).
struct RoadPrior {
  Eigen::Vector3d enu{0, 0, 0};
  double sigma_h_m = 0.0, sigma_v_m = 0.0;
};

/// The constrained problem: position = p0 + basis * theta (basis columns orthonormal, 2 or 3),
/// plus, when plane_sigma_m > 0, the pseudo-observation normal . (position - p0) = 0.
struct RoadLeastSquares {
  Eigen::Vector3d p0_enu{0, 0, 0};
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
  int position_parameters = 3;
  Eigen::Vector3d plane_normal{0, 0, 0};
  double plane_sigma_m = 0.0;
  Eigen::Vector3d start_enu{0, 0, 0};  // where the iteration starts (on the constraint)
  RoadPrior prior;
};

/// Gauss-Newton on the observations (clocks per constellation group). Allocation-free.
RoadSolution solve_road_least_squares(const RoadObservations& obs, const RoadLeastSquares& problem,
                                      const RoadPlane& plane, const LocalTangentFrame& frame);

}  // namespace urbantoll::gnss
