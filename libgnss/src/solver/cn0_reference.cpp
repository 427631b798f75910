#include "gnss/solver/cn0_reference.hpp"

#include <algorithm>

namespace urbantoll::gnss {

std::string Cn0ReferenceOptions::validate() const {
  if (!(quantile > 0.0 && quantile < 1.0)) return "cn0 reference quantile must be in (0, 1)";
  if (!(decay_per_epoch > 0.0 && decay_per_epoch <= 1.0)) return "cn0 reference decay must be in (0, 1]";
  if (!(min_samples >= 0.0)) return "cn0 reference min_samples must be >= 0";
  return {};
}

Cn0Reference::Cn0Reference(Cn0ReferenceOptions options, double initial_dbhz)
    : options_(options), reference_dbhz_(initial_dbhz) {}

void Cn0Reference::observe(const MeasurementSet& ms) {
  if (!options_.adaptive) return;
  double total = 0.0;
  for (double& c : histogram_) {
    c *= options_.decay_per_epoch;
    total += c;
  }
  for (const Measurement& m : ms) {
    if (!(m.cn0_dbhz > 0.0)) continue;
    const int bin = std::clamp(static_cast<int>(m.cn0_dbhz), 0, static_cast<int>(histogram_.size()) - 1);
    histogram_[bin] += 1.0;
    total += 1.0;
  }
  if (total < options_.min_samples) return;  // too little seen yet: keep the reference
  double acc = 0.0;
  for (int bin = 0; bin < static_cast<int>(histogram_.size()); ++bin) {
    acc += histogram_[bin];
    if (acc >= options_.quantile * total) {
      reference_dbhz_ = bin + 0.5;
      return;
    }
  }
}

}  // namespace urbantoll::gnss
