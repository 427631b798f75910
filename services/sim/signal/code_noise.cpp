#include "sim/signal/code_noise.hpp"

#include <cmath>

#include "gnss/core/constants.hpp"

namespace urbantoll::sim {

double chip_length_m(gnss::GnssSystem system) {
  switch (system) {
    case gnss::GnssSystem::Glonass:
      return gnss::kSpeedOfLight_mps / 0.511e6;
    case gnss::GnssSystem::Beidou:
      return gnss::kSpeedOfLight_mps / 2.046e6;
    default:
      return gnss::kSpeedOfLight_mps / 1.023e6;
  }
}

double dll_sigma_chips(const DllOptions& o, double cn0_dbhz) {
  const double cn0 = std::pow(10.0, cn0_dbhz / 10.0);
  const double d = o.correlator_spacing_chips;
  const double v =
      o.loop_bandwidth_hz * d / (2.0 * cn0) * (1.0 + 2.0 / (o.integration_time_s * cn0 * (2.0 - d)));
  return std::sqrt(v);
}

double dll_sigma_m(const DllOptions& o, double cn0_dbhz, gnss::GnssSystem system) {
  return dll_sigma_chips(o, cn0_dbhz) * chip_length_m(system);
}

double pll_sigma_m(const DllOptions& o, double cn0_dbhz, double lambda_m) {
  const double cn0 = std::pow(10.0, cn0_dbhz / 10.0);
  const double v = o.pll_bandwidth_hz / cn0 * (1.0 + 1.0 / (2.0 * o.integration_time_s * cn0));
  return lambda_m / (2.0 * gnss::kPi) * std::sqrt(v);
}

}  // namespace urbantoll::sim
