// Protection levels of a recursive (tracking) estimator: a fault-free term from the posterior
// position covariance, inflated for time-correlated errors, plus the worst undetected bias.
#pragma once

#include <Eigen/Core>

#include "gnss/core/static_vector.hpp"
#include "gnss/integrity/protection_levels.hpp"
#include "gnss/integrity/thresholds.hpp"

namespace urbantoll::gnss {

using BiasEffects = StaticVector<Eigen::Vector3d, kMaxSatsPerEpoch>;

/// Variance factor of an AR(1) error with rho = exp(-dt / correlation time): urban pseudorange
/// errors persist from epoch to epoch, which a white-noise covariance ignores. 1 when time <= 0.
double correlation_inflation(double dt_s, double correlation_time_s);

/// PL = k(Pmd) * sigma * inflation + max_i |effect_i|, with sigma the major semi-axis (horizontal)
/// or the up sigma (vertical) of `position_cov_enu`, and effect_i the ENU position error that
/// accepted measurement i causes with a bias just inside its acceptance bound.
ProtectionLevels filter_protection_levels(const Eigen::Matrix3d& position_cov_enu, double inflation,
                                          const BiasEffects& bias_effects_enu,
                                          const IntegrityThresholds& thresholds);

}  // namespace urbantoll::gnss
