// Robust: consensus search against NLOS signals. Weighted random subsets are solved as one
// linearised step from the all-satellite solution, scored by a truncated-quadratic cost; the
// winning consistent set is re-solved and checked by the WLS + FDE unit.
#pragma once

#include <memory>
#include <string>

#include "gnss/integrity/thresholds.hpp"
#include "gnss/solver/estimator.hpp"
#include "gnss/solver/wls_fde_estimator.hpp"

namespace urbantoll::gnss {

struct ConsensusOptions {
  int trials = 48;            // subsets tried at most per epoch (the RANSAC bound usually stops earlier)
  double inlier_sigma = 3.0;  // |v| / sigma below this counts as consistent (3 sigma: 0.3 % false outliers)
  std::string validate() const;
};

class ConsensusEstimator final : public Estimator {
 public:
  /// `fde`: the exclusion that checks the consensus set, and the GDOP limit. Throws
  /// std::invalid_argument with the options' validate() message.
  ConsensusEstimator(ConsensusOptions options, WlsFdeOptions fde,
                     std::shared_ptr<const IntegrityThresholds> thresholds);
  Estimate estimate(const EpochInput& in, Fix& fix) override;

 private:
  ConsensusOptions options_;
  WlsFdeOptions fde_;
  std::shared_ptr<const IntegrityThresholds> thresholds_;
};

}  // namespace urbantoll::gnss
