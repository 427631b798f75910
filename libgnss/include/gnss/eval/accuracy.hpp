// Accuracy statistics of a set of fixes against truth: availability, horizontal / vertical error
// median, p95 and max, and how often the error exceeds the protection level of a valid fix.
#pragma once

#include <vector>

namespace urbantoll::gnss {

struct ErrorSample {
  bool has_fix = false;
  bool valid = false;  // fix flagged valid/excluded (integrity-checked)
  double h_error_m = 0.0;
  double v_error_m = 0.0;
  double hpl_m = 0.0;
  double vpl_m = 0.0;
};

struct Percentiles {
  double median = 0.0, p95 = 0.0, max = 0.0;
  int count = 0;
};
/// Nearest-rank percentiles of values (not sorted on input).
Percentiles percentiles(std::vector<double> values);

struct AccuracyReport {
  int truth_epochs = 0;
  int fixes = 0;
  double availability_pct = 0.0;
  Percentiles horizontal, vertical;
  Percentiles three_d;  // sqrt(h^2 + v^2): the Urban Trench paper's figure
  int valid_fixes = 0;
  double valid_pct = 0.0;  // share of truth epochs with an integrity-checked fix
  Percentiles horizontal_valid;
  int hpl_exceeded = 0;  // valid fixes with H error > HPL
  int vpl_exceeded = 0;
  double hpl_exceeded_pct = 0.0;  // of valid fixes
  double vpl_exceeded_pct = 0.0;
};
AccuracyReport accuracy_report(const std::vector<ErrorSample>& samples);

}  // namespace urbantoll::gnss
