#include "gnss/map_aided/plane_fusion.hpp"

namespace urbantoll::gnss {

RoadSolution solve_plane_fusion(const RoadObservations& obs, const RoadPlane& plane,
                                const LocalTangentFrame& frame, double lateral_m, double lateral_sigma_m,
                                const Eigen::Vector3d& start_enu, const RoadPrior& prior) {
  // The full position; the plane (shifted by the lateral offset) observed with its sigma.
  RoadLeastSquares p;
  p.p0_enu = plane.start_enu + lateral_m * plane.normal;
  p.basis = Eigen::Matrix3d::Identity();
  p.position_parameters = 3;
  p.plane_normal = plane.normal;
  p.plane_sigma_m = lateral_sigma_m;
  p.start_enu = start_enu;
  p.prior = prior;
  return solve_road_least_squares(obs, p, plane, frame);
}

}  // namespace urbantoll::gnss
