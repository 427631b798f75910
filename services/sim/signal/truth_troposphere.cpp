#include "sim/signal/truth_troposphere.hpp"

#include <algorithm>
#include <cmath>

#include "gnss/core/constants.hpp"

namespace urbantoll::sim {

TruthTroposphere::TruthTroposphere(const gnss::Geodetic& site, const TruthTroposphereOptions& options,
                                   Random& rng) {
  const double h = std::clamp(site.height_m, -500.0, 9000.0);
  const double p_std = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double t_std = 288.15 - 6.5e-3 * h;
  meteo_.pressure_hpa = p_std + rng.normal(0.0, options.pressure_sigma_hpa);
  meteo_.temperature_k = t_std + rng.normal(0.0, options.temperature_sigma_k);
  meteo_.relative_humidity = rng.uniform(options.humidity_min, options.humidity_max);
  compute_zenith();
}

TruthTroposphere::TruthTroposphere(const SurfaceMeteo& meteo) : meteo_(meteo) { compute_zenith(); }

void TruthTroposphere::compute_zenith() {
  // Hopfield (1969), as in Hofmann-Wellenhof et al., GNSS (2008) section 5.3.3:
  //   dry: 1e-6/5 * 77.64 p/T * h_d,   h_d = 40136 + 148.72 (T - 273.16) m
  //   wet: 1e-6/5 * (-12.96 T + 3.718e5) e/T^2 * h_w,   h_w = 11000 m
  const double t = meteo_.temperature_k;
  const double e =
      meteo_.relative_humidity * 6.11 * std::exp(17.27 * (t - 273.15) / (t - 35.86));  // Tetens, hPa
  const double hd = 40136.0 + 148.72 * (t - 273.16);
  zenith_dry_m_ = 1e-6 / 5.0 * 77.64 * meteo_.pressure_hpa / t * hd;
  zenith_wet_m_ = 1e-6 / 5.0 * (-12.96 * t + 3.718e5) * e / (t * t) * 11000.0;
}

double TruthTroposphere::slant_m(double elevation_rad) const {
  const double el_deg = std::max(0.0, elevation_rad) * gnss::kRadToDeg;
  const double md = 1.0 / std::sin(std::sqrt(el_deg * el_deg + 6.25) * gnss::kDegToRad);
  const double mw = 1.0 / std::sin(std::sqrt(el_deg * el_deg + 2.25) * gnss::kDegToRad);
  return zenith_dry_m_ * md + zenith_wet_m_ * mw;
}

}  // namespace urbantoll::sim
