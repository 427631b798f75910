#include "sim/signal/signal_strength.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::sim {

double direct_cn0_dbhz(const SignalStrengthOptions& o, double elevation_rad) {
  const double s = std::clamp(std::sin(elevation_rad), 0.0, 1.0);
  return o.cn0_horizon_dbhz + (o.cn0_zenith_dbhz - o.cn0_horizon_dbhz) * s;
}

double reflection_amplitude(const SignalStrengthOptions& o, int reflections) {
  const double pol_db = reflections % 2 == 1 ? o.polarization_loss_db : 0.0;
  return std::pow(10.0, -(o.reflection_loss_db * reflections + pol_db) / 20.0);
}

}  // namespace urbantoll::sim
