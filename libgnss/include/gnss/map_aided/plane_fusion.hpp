// Plane fusion (Fouque & Bonnifait §3.5): the full position and the clocks, with the road's
// vertical plane as one more observation whose sigma is the vehicle's spread across the road.
#pragma once

#include "gnss/map_aided/road_solution.hpp"

namespace urbantoll::gnss {

/// Solves with the pseudo-observation "the vehicle is `lateral_m` right of the centre line, to
/// `lateral_sigma_m`", starting at `start_enu`. Needs as many rows (plane included) as unknowns.
RoadSolution solve_plane_fusion(const RoadObservations& obs, const RoadPlane& plane,
                                const LocalTangentFrame& frame, double lateral_m, double lateral_sigma_m,
                                const Eigen::Vector3d& start_enu, const RoadPrior& prior = {});

}  // namespace urbantoll::gnss
