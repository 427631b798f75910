// The trench protection level: a bound on the position error from what the Urban Trench may have
// got wrong (the bias each range may still carry: a correction's error, a class near a wall top).
#pragma once

#include <Eigen/Core>

#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls_options.hpp"
#include "gnss/urban_trench/nlos_correction.hpp"

namespace urbantoll::gnss {

struct TrenchProtection {
  bool valid = false;  // a solution at the fix could be formed
  double hpl_m = 0.0, vpl_m = 0.0;
};

/// HPL = k_h sigma_H + sum_i |slope_h,i| b_i (VPL likewise), over the ranges the estimator was
/// given (`used`, the trench stage's output), linearised at `position_m`. b_i: a corrected range's
/// 3-sigma correction error; a LOS range near a wall top: the NLOS path it would carry; a range
/// kept as measured: its predicted extra path (4 W when predicted blocked); a disputed or
/// confident LOS range: 0. `sats` is aligned with the stage's input (dropped ones are skipped).
TrenchProtection trench_protection_level(const MeasurementSet& used, const TrenchSats& sats, double width_m,
                                         const WlsOptions& wls, double gps_tow_s, double day_of_year,
                                         const Eigen::Vector3d& position_m, double k_h, double k_v);

}  // namespace urbantoll::gnss
