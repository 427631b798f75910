// Receiver-adaptive C/N0 reference of the weighting law: receivers and antennas differ by several
// dB, so the reference follows a quantile of the C/N0 the receiver reported so far (its LOS level).
#pragma once

#include <array>
#include <string>

#include "gnss/solver/measurement.hpp"

namespace urbantoll::gnss {

struct Cn0ReferenceOptions {
  bool adaptive = true;
  double quantile = 0.9;           // the 90th percentile: mostly line-of-sight signals
  double decay_per_epoch = 0.998;  // histogram memory of ~500 epochs (1 / (1 - decay))
  double min_samples = 8.0;        // keep the configured reference until this many were seen
  std::string validate() const;
};

class Cn0Reference {
 public:
  Cn0Reference(Cn0ReferenceOptions options, double initial_dbhz);

  /// Adds one epoch's C/N0 values and updates the reference.
  void observe(const MeasurementSet& ms);
  double reference_dbhz() const { return reference_dbhz_; }

 private:
  Cn0ReferenceOptions options_;
  double reference_dbhz_;
  std::array<double, 64> histogram_{};  // decaying counts per 1 dB-Hz bin
};

}  // namespace urbantoll::gnss
