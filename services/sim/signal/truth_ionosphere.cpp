#include "sim/signal/truth_ionosphere.hpp"

#include <algorithm>
#include <cmath>

#include "gnss/atmosphere/klobuchar.hpp"
#include "gnss/core/constants.hpp"

namespace urbantoll::sim {
namespace {
constexpr double kEarthRadius_m = 6371e3;
}

gnss::KlobucharCoefficients default_klobuchar() {
  gnss::KlobucharCoefficients k;
  k.alpha = {0.1397e-07, -0.7451e-08, -0.5960e-07, 0.1192e-06};
  k.beta = {0.1270e+06, -0.1966e+06, 0.6554e+05, 0.2621e+06};
  k.valid = true;
  return k;
}

TruthIonosphere::TruthIonosphere(const gnss::KlobucharCoefficients& gps_klobuchar,
                                 const TruthIonosphereOptions& options, Random& rng)
    : klobuchar_(gps_klobuchar.valid ? gps_klobuchar : default_klobuchar()), options_(options) {
  scale_mean_ = rng.uniform(options.scale_min, options.scale_max);
  scale_phase_rad_ = rng.uniform(0.0, 2.0 * gnss::kPi);
  wave_phase_rad_ = rng.uniform(0.0, 2.0 * gnss::kPi);
  wave_dir_rad_ = rng.uniform(0.0, 2.0 * gnss::kPi);
}

double TruthIonosphere::vertical_l1_m(double gps_tow_s, const gnss::Geodetic& rx,
                                      const gnss::AzEl& azel) const {
  // Pierce point on the shell (spherical Earth).
  const double re = kEarthRadius_m;
  const double h = options_.shell_height_m;
  const double psi =
      gnss::kPi / 2.0 - azel.elevation_rad - std::asin(re / (re + h) * std::cos(azel.elevation_rad));
  const double lat = std::asin(std::sin(rx.lat_rad) * std::cos(psi) +
                               std::cos(rx.lat_rad) * std::sin(psi) * std::cos(azel.azimuth_rad));
  const double lon = rx.lon_rad + std::asin(std::sin(psi) * std::sin(azel.azimuth_rad) / std::cos(lat));
  // Klobuchar's zenith delay at the pierce point (its obliquity factor at 90 deg is 1 + 16 * 0.03^3).
  const gnss::Geodetic ipp{lat, lon, 0.0};
  const double zenith_obliquity = 1.0 + 16.0 * 0.03 * 0.03 * 0.03;
  const double klob_vertical =
      gnss::klobuchar_gps_delay_m(klobuchar_, gps_tow_s, ipp, gnss::AzEl{0.0, gnss::kPi / 2.0}) /
      zenith_obliquity;
  const double scale =
      scale_mean_ + options_.scale_amplitude *
                        std::sin(2.0 * gnss::kPi * gps_tow_s / options_.scale_period_s + scale_phase_rad_);
  // Plane wave travelling along wave_dir over the shell (x east, y north, metres on the sphere).
  const double x = (lon - rx.lon_rad) * std::cos(rx.lat_rad) * (re + h);
  const double y = (lat - rx.lat_rad) * (re + h);
  const double along = x * std::sin(wave_dir_rad_) + y * std::cos(wave_dir_rad_);
  const double wave =
      options_.wave_amplitude_m *
      std::sin(2.0 * gnss::kPi * (along / options_.wave_length_m - gps_tow_s / options_.wave_period_s) +
               wave_phase_rad_);
  return std::max(0.0, scale * klob_vertical + wave);
}

double TruthIonosphere::mapping(double elevation_rad) const {
  const double re = kEarthRadius_m;
  const double s = re / (re + options_.shell_height_m) * std::cos(std::max(0.0, elevation_rad));
  return 1.0 / std::sqrt(1.0 - s * s);
}

double TruthIonosphere::slant_m(double vertical_l1_m, double elevation_rad, double freq_hz) const {
  const double r = gnss::kFreqL1_hz / freq_hz;
  return vertical_l1_m * mapping(elevation_rad) * r * r;
}

}  // namespace urbantoll::sim
