// The linearised system of a converged single-epoch solution, in the form integrity monitoring
// works on: design matrix (position in ENU), residuals and sigmas of the used measurements.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "gnss/core/sat_id.hpp"
#include "gnss/core/static_vector.hpp"
#include "gnss/obs/observation.hpp"

namespace urbantoll::gnss {

inline constexpr int kMaxUnknowns = 3 + kSystemCount;
using DesignMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxSatsPerEpoch, kMaxUnknowns>;
using ResidualVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxSatsPerEpoch, 1>;
using NormalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxUnknowns, kMaxUnknowns>;

struct LinearSystem {
  int used = 0;                                   // rows: measurements in the solution
  int unknowns = 0;                               // columns: position + one clock per observed clock group
  double weighted_sse = 0.0;                      // sum (v/sigma)^2 over the rows
  DesignMatrix design_enu;                        // position columns rotated to ENU
  ResidualVector residuals;                       // v = observed - modelled, per row
  ResidualVector sigmas;                          // a-priori sigma per row
  StaticVector<int, kMaxSatsPerEpoch> row_index;  // input index of each row (input order)
};

}  // namespace urbantoll::gnss
