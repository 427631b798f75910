// Evaluation aid (hidden `solve --sat-subset along:N|across:N`): keeps N satellites per epoch
// whose azimuths lie along, or across, the direction of travel (Fouque & Bonnifait, Figs. 3-4).
#pragma once

#include <Eigen/Core>
#include <string>

#include "gnss/solver/fix.hpp"
#include "gnss/solver/measurement.hpp"

namespace urbantoll::cli {

class SatelliteSubset {
 public:
  /// `spec` is along:N or across:N (N >= 1); throws std::invalid_argument otherwise.
  explicit SatelliteSubset(const std::string& spec);
  /// Keeps the N satellites above 15 deg best aligned with (along) or most perpendicular to
  /// (across) the direction of travel between the last two fixes; all of them for the first
  /// kWarmUpFixes fixes (the paper restricts a running solution; none starts on 3 satellites).
  void select(gnss::MeasurementSet& ms) const;
  /// Learns the direction of travel from each fix.
  void observe(const gnss::Fix& fix);

 private:
  static constexpr int kWarmUpFixes = 30;
  int fixes_ = 0;
  bool along_ = true;
  int count_ = 3;
  bool have_last_ = false, have_heading_ = false;
  Eigen::Vector3d last_m_{0, 0, 0};
  double heading_rad_ = 0.0;
};

}  // namespace urbantoll::cli
