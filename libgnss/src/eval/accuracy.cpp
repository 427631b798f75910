#include "gnss/eval/accuracy.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::gnss {

Percentiles percentiles(std::vector<double> v) {
  Percentiles p;
  p.count = static_cast<int>(v.size());
  if (v.empty()) return p;
  std::sort(v.begin(), v.end());
  auto rank = [&](double q) {
    // nearest-rank: smallest value with at least q of the sample at or below it
    const auto k = static_cast<std::size_t>(std::ceil(q * static_cast<double>(v.size())));
    return v[std::min(v.size() - 1, k == 0 ? 0 : k - 1)];
  };
  const std::size_t n = v.size();
  p.median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  p.p95 = rank(0.95);
  p.max = v.back();
  return p;
}

AccuracyReport accuracy_report(const std::vector<ErrorSample>& samples) {
  AccuracyReport r;
  r.truth_epochs = static_cast<int>(samples.size());
  std::vector<double> h, v, hv, d3;
  for (const auto& s : samples) {
    if (!s.has_fix) continue;
    ++r.fixes;
    h.push_back(s.h_error_m);
    v.push_back(s.v_error_m);
    d3.push_back(std::hypot(s.h_error_m, s.v_error_m));
    if (s.valid) {
      ++r.valid_fixes;
      hv.push_back(s.h_error_m);
      if (s.h_error_m > s.hpl_m) ++r.hpl_exceeded;
      if (s.v_error_m > s.vpl_m) ++r.vpl_exceeded;
    }
  }
  if (r.truth_epochs > 0) {
    r.availability_pct = 100.0 * r.fixes / r.truth_epochs;
    r.valid_pct = 100.0 * r.valid_fixes / r.truth_epochs;
  }
  if (r.valid_fixes > 0) {
    r.hpl_exceeded_pct = 100.0 * r.hpl_exceeded / r.valid_fixes;
    r.vpl_exceeded_pct = 100.0 * r.vpl_exceeded / r.valid_fixes;
  }
  r.horizontal = percentiles(h);
  r.vertical = percentiles(v);
  r.three_d = percentiles(d3);
  r.horizontal_valid = percentiles(hv);
  return r;
}

}  // namespace urbantoll::gnss
