// Unknown elimination (Fouque & Bonnifait §3.4): the vehicle on the road's vertical plane, at a
// known lateral offset; unknowns are the along-road coordinate, the height and the clocks.
#pragma once

#include "gnss/map_aided/road_solution.hpp"

namespace urbantoll::gnss {

/// Solves on `plane` with the vehicle `lateral_m` right of the centre line, starting from the
/// projection of `start_enu`. With one constellation, 3 satellites suffice (no redundancy).
/// `prior`: a filter's prediction as a soft observation (road_solution.hpp), or none.
RoadSolution solve_unknown_elimination(const RoadObservations& obs, const RoadPlane& plane,
                                       const LocalTangentFrame& frame, double lateral_m,
                                       const Eigen::Vector3d& start_enu, const RoadPrior& prior = {});

}  // namespace urbantoll::gnss
