#include "gnss/integrity/filter_protection.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::gnss {

double correlation_inflation(double dt_s, double correlation_time_s) {
  const double rho = correlation_time_s > 0.0 ? std::exp(-dt_s / correlation_time_s) : 0.0;
  return std::sqrt((1.0 + rho) / (1.0 - rho));
}

ProtectionLevels filter_protection_levels(const Eigen::Matrix3d& c, double inflation,
                                          const BiasEffects& bias_effects_enu,
                                          const IntegrityThresholds& thresholds) {
  const double tr = c(0, 0) + c(1, 1);
  const double det = c(0, 0) * c(1, 1) - c(0, 1) * c(1, 0);
  const double major = 0.5 * tr + std::sqrt(std::max(0.0, 0.25 * tr * tr - det));
  double bias_h = 0.0, bias_v = 0.0;
  for (const Eigen::Vector3d& d : bias_effects_enu) {
    bias_h = std::max(bias_h, std::hypot(d.x(), d.y()));
    bias_v = std::max(bias_v, std::fabs(d.z()));
  }
  ProtectionLevels pl;
  pl.hpl_m = thresholds.horizontal_multiplier() * std::sqrt(std::max(0.0, major)) * inflation + bias_h;
  pl.vpl_m = thresholds.vertical_multiplier() * std::sqrt(std::max(0.0, c(2, 2))) * inflation + bias_v;
  pl.available = true;
  return pl;
}

}  // namespace urbantoll::gnss
