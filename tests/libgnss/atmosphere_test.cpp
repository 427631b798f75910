// Atmosphere: GPS Klobuchar against an evaluation of the IS-GPS-200 algorithm written here, BeiDou
// Klobuchar against the BDS-SIS-ICD-B1I formulas, Saastamoinen against the ICAO standard atmosphere,
// Niell mapping against its physical limits and symmetries.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gnss/atmosphere/klobuchar.hpp"
#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/core/constants.hpp"

namespace urbantoll::gnss {
namespace {

constexpr double kC = 299792458.0;
constexpr double kDeg = kPi / 180.0;

// Broadcast coefficients of the UrbanNav 2019 navigation files (hksc1180.19n / .19b headers).
KlobucharCoefficients gps_coeffs() {
  KlobucharCoefficients k;
  k.alpha = {9.3132e-09, 1.4901e-08, -5.9605e-08, -1.1921e-07};
  k.beta = {8.8064e+04, 4.9152e+04, -1.3107e+05, -3.2768e+05};
  k.valid = true;
  return k;
}
KlobucharCoefficients bds_coeffs() {
  KlobucharCoefficients k;
  k.alpha = {9.3132e-09, 8.9407e-08, -1.0133e-06, 2.0862e-06};
  k.beta = {1.2493e+05, -6.8813e+05, 6.8813e+06, -7.4056e+06};
  k.valid = true;
  return k;
}

// IS-GPS-200 §20.3.3.5.2.5, step by step in semicircles (angles handed to cos/sin in radians).
double icd_gps_klobuchar_s(const KlobucharCoefficients& k, double gps_time_s, double lat_rad, double lon_rad,
                           double az_rad, double el_rad) {
  const double E = el_rad / kPi;  // semicircles
  const double phi_u = lat_rad / kPi;
  const double lambda_u = lon_rad / kPi;
  const double psi = 0.0137 / (E + 0.11) - 0.022;
  double phi_i = phi_u + psi * std::cos(az_rad);
  phi_i = std::min(0.416, std::max(-0.416, phi_i));
  const double lambda_i = lambda_u + psi * std::sin(az_rad) / std::cos(phi_i * kPi);
  const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPi);
  double t = 4.32e4 * lambda_i + gps_time_s;
  t = std::fmod(t, 86400.0);
  if (t < 0) t += 86400.0;
  const double F = 1.0 + 16.0 * (0.53 - E) * (0.53 - E) * (0.53 - E);
  double per = 0.0, amp = 0.0;
  for (int n = 3; n >= 0; --n) {
    per = per * phi_m + k.beta[n];
    amp = amp * phi_m + k.alpha[n];
  }
  if (per < 72000.0) per = 72000.0;
  if (amp < 0.0) amp = 0.0;
  const double x = 2.0 * kPi * (t - 50400.0) / per;
  if (std::fabs(x) >= 1.57) return F * 5.0e-9;
  return F * (5.0e-9 + amp * (1.0 - x * x / 2.0 + x * x * x * x / 24.0));
}

// BDS-SIS-ICD-B1I §5.2.4.7 (radians; the polynomials take |phi_M / pi|).
double icd_bds_klobuchar_s(const KlobucharCoefficients& k, double bdt_sow, double lat_rad, double lon_rad,
                           double az_rad, double el_rad) {
  const double R = 6378.0, h = 375.0;  // km
  const double psi = kPi / 2.0 - el_rad - std::asin(R / (R + h) * std::cos(el_rad));
  const double phi_m =
      std::asin(std::sin(lat_rad) * std::cos(psi) + std::cos(lat_rad) * std::sin(psi) * std::cos(az_rad));
  const double lambda_m = lon_rad + std::asin(std::sin(psi) * std::sin(az_rad) / std::cos(phi_m));
  const double x = std::fabs(phi_m / kPi);
  double a2 = k.alpha[0] + k.alpha[1] * x + k.alpha[2] * x * x + k.alpha[3] * x * x * x;
  double a4 = k.beta[0] + k.beta[1] * x + k.beta[2] * x * x + k.beta[3] * x * x * x;
  if (a2 < 0) a2 = 0;
  if (a4 >= 172800.0) a4 = 172800.0;
  if (a4 < 72000.0) a4 = 72000.0;
  double t = std::fmod(bdt_sow + lambda_m * 43200.0 / kPi, 86400.0);
  if (t < 0) t += 86400.0;
  const double iz =
      std::fabs(t - 50400.0) < a4 / 4.0 ? 5e-9 + a2 * std::cos(2.0 * kPi * (t - 50400.0) / a4) : 5e-9;
  const double ratio = R / (R + h) * std::cos(el_rad);
  return iz / std::sqrt(1.0 - ratio * ratio);
}

double obliquity_gps(double el_rad) {
  const double e = el_rad / kPi;
  return 1.0 + 16.0 * std::pow(0.53 - e, 3.0);
}

struct Site {
  double lat_deg, lon_deg;
};
const std::vector<Site> kNorth = {{22.3, 114.18}, {52.51, 13.38}, {35.0, -106.0}, {75.0, 20.0}, {5.0, -60.0}};
const std::vector<Site> kSouth = {{-33.87, 151.21}, {-23.5, -46.6}, {-70.0, 10.0}, {-5.0, 120.0}};

TEST(Klobuchar, GpsMatchesIcdAlgorithm) {
  const KlobucharCoefficients k = gps_coeffs();
  std::vector<Site> sites = kNorth;
  sites.insert(sites.end(), kSouth.begin(), kSouth.end());
  int compared = 0;
  for (const auto& s : sites) {
    for (double el_deg : {5.0, 12.0, 30.0, 45.0, 60.0, 89.0}) {
      for (double az_deg : {0.0, 45.0, 135.0, 200.0, 315.0}) {
        for (double tow : {0.0, 21600.0, 45873.997, 50400.0, 64800.0, 302400.0, 604000.0}) {
          const Geodetic g{s.lat_deg * kDeg, s.lon_deg * kDeg, 50.0};
          const double got = klobuchar_gps_delay_m(k, tow, g, AzEl{az_deg * kDeg, el_deg * kDeg});
          const double ref =
              kC * icd_gps_klobuchar_s(k, tow, g.lat_rad, g.lon_rad, az_deg * kDeg, el_deg * kDeg);
          ASSERT_NEAR(got, ref, 1e-9 * ref + 1e-9)
              << s.lat_deg << " " << el_deg << " " << az_deg << " " << tow;
          ++compared;
        }
      }
    }
  }
  EXPECT_EQ(compared, 9 * 6 * 5 * 7);
}

TEST(Klobuchar, GpsNightFloorIsFiveNanosecondsTimesObliquity) {
  const KlobucharCoefficients k = gps_coeffs();
  for (const auto& s : kNorth) {
    for (double el_deg : {5.0, 20.0, 45.0, 90.0}) {
      // Local midnight at the receiver longitude; the pierce point is within ~1.5 h of it.
      double tow = std::fmod(0.0 - s.lon_deg / 180.0 * 43200.0 + 86400.0, 86400.0) + 2 * 86400.0;
      const Geodetic g{s.lat_deg * kDeg, s.lon_deg * kDeg, 0.0};
      const double d = klobuchar_gps_delay_m(k, tow, g, AzEl{1.0, el_deg * kDeg});
      EXPECT_NEAR(d, kC * 5e-9 * obliquity_gps(el_deg * kDeg), 1e-9) << s.lat_deg << " " << el_deg;
    }
  }
  // At zenith the night delay is c * 5 ns * (1 + 16 * 0.03^3) = 1.4996 m.
  EXPECT_NEAR(klobuchar_gps_delay_m(k, 0.0, Geodetic{0.0, 0.0, 0.0}, AzEl{0.0, 90.0 * kDeg}), 1.49961, 1e-4);
}

TEST(Klobuchar, GpsDaytimePeakAtFourteenLocal) {
  // Zenith, azimuth 0: the pierce point is psi = 0.0137/0.61 - 0.022 semicircles north of the user.
  const KlobucharCoefficients k = gps_coeffs();
  for (const auto& s : kNorth) {
    const double psi = 0.0137 / 0.61 - 0.022;
    const double phi_i = std::min(0.416, s.lat_deg / 180.0 + psi);
    const double lambda_i = s.lon_deg / 180.0;
    const double phi_m = phi_i + 0.064 * std::cos((lambda_i - 1.617) * kPi);
    const double amp = std::max(0.0, k.alpha[0] + k.alpha[1] * phi_m + k.alpha[2] * phi_m * phi_m +
                                         k.alpha[3] * phi_m * phi_m * phi_m);
    const double tow = std::fmod(50400.0 - 43200.0 * lambda_i + 86400.0, 86400.0) + 86400.0;
    const Geodetic g{s.lat_deg * kDeg, s.lon_deg * kDeg, 0.0};
    const double peak = klobuchar_gps_delay_m(k, tow, g, AzEl{0.0, 90.0 * kDeg});
    EXPECT_NEAR(peak, kC * obliquity_gps(90.0 * kDeg) * (5e-9 + amp), 1e-6) << s.lat_deg;
    // An hour either side the delay is smaller, and symmetric (the cosine is even).
    const double before = klobuchar_gps_delay_m(k, tow - 3600.0, g, AzEl{0.0, 90.0 * kDeg});
    const double after = klobuchar_gps_delay_m(k, tow + 3600.0, g, AzEl{0.0, 90.0 * kDeg});
    if (amp > 0.0) {
      EXPECT_LT(before, peak) << s.lat_deg;
    } else {
      EXPECT_NEAR(peak, kC * 5e-9 * obliquity_gps(90.0 * kDeg), 1e-9) << s.lat_deg;  // amplitude clipped at 0
    }
    EXPECT_NEAR(before, after, 1e-9);
  }
}

TEST(Klobuchar, InvalidOrBelowHorizonGivesZero) {
  KlobucharCoefficients k = gps_coeffs();
  const Geodetic g{0.5, 2.0, 0.0};
  EXPECT_EQ(klobuchar_gps_delay_m(k, 50400.0, g, AzEl{0.0, -0.01}), 0.0);
  EXPECT_EQ(klobuchar_beidou_delay_m(bds_coeffs(), 50400.0, g, AzEl{0.0, -0.01}), 0.0);
  k.valid = false;
  EXPECT_EQ(klobuchar_gps_delay_m(k, 50400.0, g, AzEl{0.0, 1.0}), 0.0);
}

TEST(Klobuchar, BeidouMatchesIcdNorthernHemisphere) {
  const KlobucharCoefficients k = bds_coeffs();
  for (const auto& s : kNorth) {
    for (double el_deg : {7.0, 15.0, 30.0, 60.0, 90.0}) {
      for (double az_deg : {0.0, 90.0, 150.0, 330.0}) {
        for (double sow : {3600.0, 20000.0, 45873.997, 50400.0, 61000.0, 400000.0}) {
          const Geodetic g{s.lat_deg * kDeg, s.lon_deg * kDeg, 10.0};
          // keep the pierce point in the northern hemisphere
          if (s.lat_deg < 8.0 && az_deg > 90.0 && az_deg < 270.0) continue;
          const double got = klobuchar_beidou_delay_m(k, sow, g, AzEl{az_deg * kDeg, el_deg * kDeg});
          const double ref =
              kC * icd_bds_klobuchar_s(k, sow, g.lat_rad, g.lon_rad, az_deg * kDeg, el_deg * kDeg);
          ASSERT_NEAR(got, ref, 1e-9 * ref + 1e-9)
              << s.lat_deg << " " << el_deg << " " << az_deg << " " << sow;
        }
      }
    }
  }
}

TEST(Klobuchar, BeidouZenithAtFourteenLocal) {
  // At zenith psi = 0, the pierce point is the user and the slant factor is 1:
  // delay = c (5 ns + A2(|lat| / pi)) when the local time is 14:00.
  const KlobucharCoefficients k = bds_coeffs();
  for (const auto& s : kNorth) {
    const double x = std::fabs(s.lat_deg) / 180.0;
    const double a2 = std::max(0.0, k.alpha[0] + x * (k.alpha[1] + x * (k.alpha[2] + x * k.alpha[3])));
    const double sow = std::fmod(50400.0 - s.lon_deg / 180.0 * 43200.0 + 86400.0, 86400.0) + 3 * 86400.0;
    const Geodetic g{s.lat_deg * kDeg, s.lon_deg * kDeg, 0.0};
    EXPECT_NEAR(klobuchar_beidou_delay_m(k, sow, g, AzEl{0.0, 90.0 * kDeg}), kC * (5e-9 + a2), 1e-6)
        << s.lat_deg;
    // Night: 5 ns times the B1I obliquity 1 / sqrt(1 - (R cos E / (R + h))^2). With the shortest
    // period A4 = 72000 s the daytime cosine spans 14:00 +- 5 h, so 02:00 +- 1 h (where the pierce
    // point of a low satellite can be) is on the floor.
    KlobucharCoefficients short_day = k;
    short_day.beta = {72000.0, 0.0, 0.0, 0.0};
    for (double el_deg : {10.0, 30.0, 90.0}) {
      const double ratio = 6378.0 / 6753.0 * std::cos(el_deg * kDeg);
      const double night = klobuchar_beidou_delay_m(short_day, sow - 43200.0, g, AzEl{0.3, el_deg * kDeg});
      EXPECT_NEAR(night, kC * 5e-9 / std::sqrt(1.0 - ratio * ratio), 1e-6) << el_deg;
    }
  }
}

TEST(Klobuchar, BeidouSouthernHemisphereUsesAbsoluteLatitude) {
  // BDS-SIS-ICD-B1I: A2 = sum alpha_n |phi_M / pi|^n (likewise A4): the model is symmetric about
  // the equator. At 33.87 S the zenith 14:00 delay must equal the one at 33.87 N.
  const KlobucharCoefficients k = bds_coeffs();
  for (const auto& s : kSouth) {
    const double x = std::fabs(s.lat_deg) / 180.0;
    const double a2 = std::max(0.0, k.alpha[0] + x * (k.alpha[1] + x * (k.alpha[2] + x * k.alpha[3])));
    const double sow = std::fmod(50400.0 - s.lon_deg / 180.0 * 43200.0 + 86400.0, 86400.0) + 86400.0;
    const Geodetic south{s.lat_deg * kDeg, s.lon_deg * kDeg, 0.0};
    const Geodetic north{-s.lat_deg * kDeg, s.lon_deg * kDeg, 0.0};
    const double ds = klobuchar_beidou_delay_m(k, sow, south, AzEl{0.0, 90.0 * kDeg});
    EXPECT_NEAR(ds, kC * (5e-9 + a2), 1e-6) << s.lat_deg;
    EXPECT_NEAR(ds, klobuchar_beidou_delay_m(k, sow, north, AzEl{0.0, 90.0 * kDeg}), 1e-6) << s.lat_deg;
    for (double el_deg : {15.0, 45.0}) {
      for (double sow2 : {40000.0, 50400.0, 55000.0}) {
        const double got = klobuchar_beidou_delay_m(k, sow2, south, AzEl{1.0, el_deg * kDeg});
        const double ref =
            kC * icd_bds_klobuchar_s(k, sow2, south.lat_rad, south.lon_rad, 1.0, el_deg * kDeg);
        EXPECT_NEAR(got, ref, 1e-6) << s.lat_deg << " " << el_deg << " " << sow2;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Troposphere

// Davis (1985) zenith hydrostatic delay from surface pressure.
double davis_zhd(double p_hpa, double lat_rad, double h_m) {
  return 0.0022768 * p_hpa / (1.0 - 0.00266 * std::cos(2.0 * lat_rad) - 0.00028e-3 * h_m);
}

TEST(Troposphere, SaastamoinenHydrostaticOnStandardAtmosphere) {
  // ICAO standard atmosphere pressures [hPa] at 0, 1, 2 and 5 km.
  struct Level {
    double h_m, p_hpa;
  };
  const Level levels[] = {{0.0, 1013.25}, {1000.0, 898.76}, {2000.0, 795.01}, {5000.0, 540.48}};
  for (double lat_deg : {0.0, 45.0, 70.0}) {
    double previous = 1e9;
    for (const auto& l : levels) {
      const Geodetic g{lat_deg * kDeg, 0.3, l.h_m};
      const ZenithDelays z = saastamoinen_zenith(g, 0.0);
      EXPECT_NEAR(z.hydrostatic_m, davis_zhd(l.p_hpa, g.lat_rad, l.h_m), 2e-3 * z.hydrostatic_m)
          << lat_deg << " " << l.h_m;
      EXPECT_LT(z.hydrostatic_m, previous);
      previous = z.hydrostatic_m;
    }
  }
  // Orders of magnitude: 2.31 m at sea level (45 deg), about 2.05 m at 1 km.
  EXPECT_NEAR(saastamoinen_zenith(Geodetic{45.0 * kDeg, 0.0, 0.0}).hydrostatic_m, 2.3070, 2e-3);
  EXPECT_NEAR(saastamoinen_zenith(Geodetic{45.0 * kDeg, 0.0, 1000.0}).hydrostatic_m, 2.047, 3e-3);
}

TEST(Troposphere, SaastamoinenWetFromVapourPressure) {
  // 15 C at sea level, relative humidity 70 %: Magnus saturation pressure 17.05 hPa -> e = 11.93 hPa,
  // wet delay 0.002277 (1255 / T + 0.05) e = 0.120 m.
  const double t_k = 288.15;
  const double es = 6.1078 * std::exp(17.27 * 15.0 / (15.0 + 237.3));
  const double expected = 0.002277 * (1255.0 / t_k + 0.05) * 0.7 * es;
  const ZenithDelays z = saastamoinen_zenith(Geodetic{0.9, 0.2, 0.0}, 0.7);
  EXPECT_NEAR(z.wet_m, expected, 0.02 * expected);
  EXPECT_EQ(saastamoinen_zenith(Geodetic{0.9, 0.2, 0.0}, 0.0).wet_m, 0.0);
  // Drier and colder aloft.
  EXPECT_LT(saastamoinen_zenith(Geodetic{0.9, 0.2, 3000.0}, 0.7).wet_m, z.wet_m);
}

TEST(Troposphere, NiellMappingLimits) {
  for (double lat_deg : {-60.0, -20.0, 0.0, 10.0, 30.0, 45.0, 52.5, 80.0}) {
    for (double doy : {1.0, 100.0, 200.0, 300.0}) {
      for (double h : {0.0, 500.0, 2000.0}) {
        const Geodetic g{lat_deg * kDeg, 0.1, h};
        const MappingFactors z = niell_mapping(g, 90.0 * kDeg, doy);
        EXPECT_NEAR(z.hydrostatic, 1.0, 1e-9);
        EXPECT_NEAR(z.wet, 1.0, 1e-9);
        const MappingFactors m30 = niell_mapping(g, 30.0 * kDeg, doy);
        EXPECT_NEAR(m30.hydrostatic, 2.0, 0.02 * 2.0);
        EXPECT_NEAR(m30.wet, 2.0, 0.02 * 2.0);
        EXPECT_LT(m30.hydrostatic, 2.0);  // Earth curvature: below the flat-Earth 1/sin
        const MappingFactors m5 = niell_mapping(g, 5.0 * kDeg, doy);
        // Niell (1996): about 10.15 (hydrostatic) and 10.75 (wet) at 5 degrees
        EXPECT_GT(m5.hydrostatic, 9.9);
        EXPECT_LT(m5.hydrostatic, 10.45);
        EXPECT_GT(m5.wet, 10.5);
        EXPECT_LT(m5.wet, 11.0);
        EXPECT_LT(m5.hydrostatic, 1.0 / std::sin(5.0 * kDeg));
        EXPECT_GT(m5.wet, m5.hydrostatic);  // the wet layer is lower, closer to flat
        // monotonic in elevation
        EXPECT_GT(niell_mapping(g, 4.0 * kDeg, doy).hydrostatic, m5.hydrostatic);
      }
    }
  }
}

TEST(Troposphere, NiellSeasonalSymmetry) {
  // The southern hemisphere season is the northern one shifted by half a year.
  for (double lat_deg : {20.0, 45.0, 70.0}) {
    for (double doy : {10.0, 150.0}) {
      const MappingFactors n =
          niell_mapping(Geodetic{lat_deg * kDeg, 0.0, 0.0}, 7.0 * kDeg, doy + 365.25 / 2.0);
      const MappingFactors s = niell_mapping(Geodetic{-lat_deg * kDeg, 0.0, 0.0}, 7.0 * kDeg, doy);
      EXPECT_NEAR(n.hydrostatic, s.hydrostatic, 1e-12);
      EXPECT_NEAR(n.wet, s.wet, 1e-12);
    }
  }
  // Within 15 degrees of the equator there is no seasonal term.
  EXPECT_NEAR(niell_mapping(Geodetic{10.0 * kDeg, 0.0, 0.0}, 6.0 * kDeg, 28.0).hydrostatic,
              niell_mapping(Geodetic{10.0 * kDeg, 0.0, 0.0}, 6.0 * kDeg, 210.0).hydrostatic, 1e-12);
  // At 45 deg the hydrostatic mapping at low elevation changes with the season (Niell amplitude).
  EXPECT_GT(std::fabs(niell_mapping(Geodetic{45.0 * kDeg, 0.0, 0.0}, 5.0 * kDeg, 28.0).hydrostatic -
                      niell_mapping(Geodetic{45.0 * kDeg, 0.0, 0.0}, 5.0 * kDeg, 210.0).hydrostatic),
            1e-3);
}

TEST(Troposphere, SlantDelay) {
  const Geodetic g{52.5 * kDeg, 13.4 * kDeg, 40.0};
  const ZenithDelays z = saastamoinen_zenith(g, 0.7);
  for (double el_deg : {3.0, 10.0, 30.0, 60.0, 90.0}) {
    const double el = el_deg * kDeg;
    EXPECT_NEAR(tropo_delay_m(g, el, 120.0, TropoMapping::Cosecant),
                (z.hydrostatic_m + z.wet_m) / std::sin(el), 1e-12);
    const MappingFactors m = niell_mapping(g, el, 120.0);
    EXPECT_NEAR(tropo_delay_m(g, el, 120.0, TropoMapping::Niell),
                z.hydrostatic_m * m.hydrostatic + z.wet_m * m.wet, 1e-12);
  }
  EXPECT_NEAR(tropo_delay_m(g, 90.0 * kDeg, 120.0), z.hydrostatic_m + z.wet_m, 1e-9);
  EXPECT_EQ(tropo_delay_m(g, -0.01, 120.0), 0.0);
  EXPECT_EQ(tropo_delay_m(g, 0.0, 120.0, TropoMapping::Cosecant), 0.0);
}

}  // namespace
}  // namespace urbantoll::gnss
