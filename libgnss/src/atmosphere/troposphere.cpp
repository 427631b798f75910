#include "gnss/atmosphere/troposphere.hpp"

#include <array>
#include <cmath>

#include "gnss/core/constants.hpp"

namespace urbantoll::gnss {
namespace {

// Niell (1996) coefficients at latitudes 15, 30, 45, 60, 75 degrees.
constexpr std::array<double, 5> kHydA = {1.2769934e-3, 1.2683230e-3, 1.2465397e-3, 1.2196049e-3,
                                         1.2045996e-3};
constexpr std::array<double, 5> kHydB = {2.9153695e-3, 2.9152299e-3, 2.9288445e-3, 2.9022565e-3,
                                         2.9024912e-3};
constexpr std::array<double, 5> kHydC = {62.610505e-3, 62.837393e-3, 63.721774e-3, 63.824265e-3,
                                         64.258455e-3};
constexpr std::array<double, 5> kAmpA = {0.0, 1.2709626e-5, 2.6523662e-5, 3.4000452e-5, 4.1202191e-5};
constexpr std::array<double, 5> kAmpB = {0.0, 2.1414979e-5, 3.0160779e-5, 7.2562722e-5, 11.723375e-5};
constexpr std::array<double, 5> kAmpC = {0.0, 9.0128400e-5, 4.3497037e-5, 84.795348e-5, 170.37206e-5};
constexpr std::array<double, 5> kWetA = {5.8021897e-4, 5.6794847e-4, 5.8118019e-4, 5.9727542e-4,
                                         6.1641693e-4};
constexpr std::array<double, 5> kWetB = {1.4275268e-3, 1.5138625e-3, 1.4572752e-3, 1.5007428e-3,
                                         1.7599082e-3};
constexpr std::array<double, 5> kWetC = {4.3472961e-2, 4.6729510e-2, 4.3908931e-2, 4.4626982e-2,
                                         5.4736038e-2};
constexpr double kHtA = 2.53e-5, kHtB = 5.49e-3, kHtC = 1.14e-3;

double interpolate(const std::array<double, 5>& table, double abs_lat_deg) {
  if (abs_lat_deg <= 15.0) return table[0];
  if (abs_lat_deg >= 75.0) return table[4];
  const double x = (abs_lat_deg - 15.0) / 15.0;
  const auto i = static_cast<std::size_t>(x);
  const double f = x - static_cast<double>(i);
  return table[i] * (1.0 - f) + table[i + 1] * f;
}

// Marini's continued fraction, normalised to 1 at zenith.
double marini(double sin_el, double a, double b, double c) {
  const double top = 1.0 + a / (1.0 + b / (1.0 + c));
  return top / (sin_el + a / (sin_el + b / (sin_el + c)));
}

}  // namespace

ZenithDelays saastamoinen_zenith(const Geodetic& rx, double humidity) {
  const double h = rx.height_m < 0.0 ? 0.0 : rx.height_m;
  const double pressure_hpa = 1013.25 * std::pow(1.0 - 2.2557e-5 * h, 5.2568);
  const double temperature_k = 15.0 - 6.5e-3 * h + 273.16;
  const double e_hpa =
      6.108 * humidity * std::exp((17.15 * temperature_k - 4684.0) / (temperature_k - 38.45));
  ZenithDelays z;
  z.hydrostatic_m =
      0.0022768 * pressure_hpa / (1.0 - 0.00266 * std::cos(2.0 * rx.lat_rad) - 0.00028 * h / 1e3);
  z.wet_m = 0.002277 * (1255.0 / temperature_k + 0.05) * e_hpa;
  return z;
}

TropoContext make_tropo_context(const Geodetic& rx, double day_of_year, double humidity) {
  TropoContext c;
  if (rx.height_m < -100.0 || rx.height_m > 1e4) return c;
  c.valid = true;
  c.zenith = saastamoinen_zenith(rx, humidity);
  const double lat_deg = rx.lat_rad * kRadToDeg;
  const double abs_lat = std::fabs(lat_deg);
  // Seasonal term: phase from day 28, shifted half a year in the southern hemisphere.
  const double doy = day_of_year - 28.0 + (lat_deg < 0.0 ? 365.25 / 2.0 : 0.0);
  const double season = std::cos(2.0 * kPi * doy / 365.25);
  c.hyd_a = interpolate(kHydA, abs_lat) - interpolate(kAmpA, abs_lat) * season;
  c.hyd_b = interpolate(kHydB, abs_lat) - interpolate(kAmpB, abs_lat) * season;
  c.hyd_c = interpolate(kHydC, abs_lat) - interpolate(kAmpC, abs_lat) * season;
  c.wet_a = interpolate(kWetA, abs_lat);
  c.wet_b = interpolate(kWetB, abs_lat);
  c.wet_c = interpolate(kWetC, abs_lat);
  c.height_km = rx.height_m / 1e3;
  return c;
}

namespace {
MappingFactors niell_from_context(const TropoContext& c, double sin_el) {
  MappingFactors m;
  m.hydrostatic = marini(sin_el, c.hyd_a, c.hyd_b, c.hyd_c) +
                  (1.0 / sin_el - marini(sin_el, kHtA, kHtB, kHtC)) * c.height_km;
  m.wet = marini(sin_el, c.wet_a, c.wet_b, c.wet_c);
  return m;
}
}  // namespace

MappingFactors niell_mapping(const TropoContext& ctx, double sin_el) {
  return niell_from_context(ctx, sin_el);
}

double tropo_delay_m(const TropoContext& c, double elevation_rad, TropoMapping mapping) {
  if (!c.valid || elevation_rad <= 0.0) return 0.0;
  const double sin_el = std::sin(elevation_rad);
  if (mapping == TropoMapping::Cosecant) return (c.zenith.hydrostatic_m + c.zenith.wet_m) / sin_el;
  const MappingFactors m = niell_from_context(c, sin_el);
  return c.zenith.hydrostatic_m * m.hydrostatic + c.zenith.wet_m * m.wet;
}

MappingFactors niell_mapping(const Geodetic& rx, double elevation_rad, double day_of_year) {
  TropoContext c = make_tropo_context(rx, day_of_year);
  if (!c.valid) {  // the mapping itself is defined at any height
    Geodetic clamped = rx;
    clamped.height_m = 0.0;
    c = make_tropo_context(clamped, day_of_year);
    c.height_km = rx.height_m / 1e3;
  }
  return niell_from_context(c, std::sin(elevation_rad));
}

double tropo_delay_m(const Geodetic& rx, double elevation_rad, double day_of_year, TropoMapping mapping,
                     double humidity) {
  return tropo_delay_m(make_tropo_context(rx, day_of_year, humidity), elevation_rad, mapping);
}

}  // namespace urbantoll::gnss
