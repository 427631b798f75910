// Horizontal and vertical protection levels: the bound on the position error that holds with
// probability 1 - Pmd (slope method for snapshots, covariance + bias term for the filter).
#pragma once

namespace urbantoll::gnss {

struct ProtectionLevels {
  double hpl_m = 0.0;
  double vpl_m = 0.0;
  bool available = false;  // false without redundancy
};

}  // namespace urbantoll::gnss
