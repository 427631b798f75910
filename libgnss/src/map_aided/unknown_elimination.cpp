#include "gnss/map_aided/unknown_elimination.hpp"

namespace urbantoll::gnss {

RoadSolution solve_unknown_elimination(const RoadObservations& obs, const RoadPlane& plane,
                                       const LocalTangentFrame& frame, double lateral_m,
                                       const Eigen::Vector3d& start_enu, const RoadPrior& prior) {
  // Position = (centre line + lateral offset) + s * along + z * up: the across-road coordinate
  // is eliminated, s and z remain.
  RoadLeastSquares p;
  p.p0_enu = plane.start_enu + lateral_m * plane.normal;
  p.p0_enu.z() = 0.0;
  p.basis.col(0) = plane.along;
  p.basis.col(1) = Eigen::Vector3d::UnitZ();
  p.position_parameters = 2;
  const RoadProjection s = plane.project(start_enu);
  p.start_enu = plane.point(s.along_m, lateral_m, start_enu.z());
  p.prior = prior;
  return solve_road_least_squares(obs, p, plane, frame);
}

}  // namespace urbantoll::gnss
