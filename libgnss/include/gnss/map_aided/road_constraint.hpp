// The chosen road as an observation for an estimator with memory (the tracking filter): the
// vehicle on a vertical plane, to a sigma given by its spread across the carriageway.
#pragma once

#include <Eigen/Core>

namespace urbantoll::gnss {

/// The vehicle `sigma_m` about the vertical plane through `point_m` (ECEF) whose horizontal unit
/// normal is `normal_ecef`.
struct RoadConstraint {
  Eigen::Vector3d point_m{0, 0, 0};
  Eigen::Vector3d normal_ecef{0, 0, 0};
  double sigma_m = 1.0;
};

}  // namespace urbantoll::gnss
