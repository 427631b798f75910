#include "gnss/solver/wls_options.hpp"

#include <cmath>

namespace urbantoll::gnss {

std::string WlsOptions::validate() const {
  if (!(elevation_mask_rad >= -kPi / 2 && elevation_mask_rad < kPi / 2))
    return "elevation mask must be in [-90, 90) degrees";
  if (!(sigma0_m > 0.0)) return "sigma0_m must be > 0";
  if (!(sigma_cn0_m >= 0.0)) return "sigma_cn0_m must be >= 0";
  if (!std::isfinite(cn0_ref_dbhz)) return "cn0_ref_dbhz must be finite";
  if (!(cn0_decade_db > 0.0)) return "cn0_decade_db must be > 0";
  if (!(code_bias_sigma_m >= 0.0)) return "code_bias_sigma_m must be >= 0";
  if (max_iterations < 1) return "max_iterations must be >= 1";
  if (!(convergence_m > 0.0)) return "convergence_m must be > 0";
  if (!(refresh_threshold_m >= convergence_m)) return "refresh_threshold_m must be >= convergence_m";
  return {};
}

}  // namespace urbantoll::gnss
