// Frames: geodetic <-> ECEF against the closed-form WGS-84 formula, round trips at the poles, the
// equator, high altitude and below the ellipsoid; ENU and azimuth/elevation against directions
// built from finite differences of the geodetic mapping.
#include "gnss/frames/frames.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "gnss/core/constants.hpp"

namespace urbantoll::gnss {
namespace {

// Difference of two angles folded into (-pi, pi].
double angle_diff(double a, double b) { return std::remainder(a - b, 2.0 * kPi); }

constexpr double kA = 6378137.0;
constexpr double kF = 1.0 / 298.257223563;
constexpr double kE2 = kF * (2.0 - kF);
constexpr double kDeg = kDegToRad;

// Textbook forward transformation (prime vertical radius of curvature).
Eigen::Vector3d closed_form_ecef(double lat, double lon, double h) {
  const double n = kA / std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  return {(n + h) * std::cos(lat) * std::cos(lon), (n + h) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kE2) + h) * std::sin(lat)};
}

// Local unit vectors from central differences of the geodetic -> ECEF map (independent of the
// library's rotation matrix).
struct LocalAxes {
  Eigen::Vector3d e, n, u;
};
LocalAxes axes_by_differences(double lat, double lon, double h) {
  const double d = 1e-7;
  LocalAxes a;
  a.n = (closed_form_ecef(lat + d, lon, h) - closed_form_ecef(lat - d, lon, h)).normalized();
  a.e = (closed_form_ecef(lat, lon + d, h) - closed_form_ecef(lat, lon - d, h)).normalized();
  a.u = (closed_form_ecef(lat, lon, h + 1.0) - closed_form_ecef(lat, lon, h - 1.0)).normalized();
  return a;
}

struct Place {
  double lat_deg, lon_deg, h_m;
};
const std::vector<Place> kPlaces = {
    {0.0, 0.0, 0.0},          {0.0, 90.0, 0.0},
    {0.0, -179.999, 10.0},    {22.30115538, 114.17900033, 6.6},
    {52.5096, 13.3762, 35.0}, {-33.8688, 151.2093, 58},
    {-89.9, 45.0, 2800.0},    {89.999, -120.0, 0.0},
    {45.0, 10.0, -430.0},     {-12.0, -77.0, -4000.0},
    {30.0, 60.0, 20200e3},    {-55.0, -70.0, 35786e3},
    {67.9, 21.1, 8848.0},
};

TEST(Frames, GeodeticToEcefMatchesClosedForm) {
  for (const auto& p : kPlaces) {
    const Ecef x = geodetic_to_ecef({p.lat_deg * kDeg, p.lon_deg * kDeg, p.h_m});
    const Eigen::Vector3d ref = closed_form_ecef(p.lat_deg * kDeg, p.lon_deg * kDeg, p.h_m);
    EXPECT_LT((x - ref).norm(), 1e-6) << p.lat_deg << " " << p.lon_deg << " " << p.h_m;
  }
  // Known radii: equatorial a, polar b = a (1 - f) = 6356752.3142 m.
  EXPECT_NEAR(geodetic_to_ecef({0.0, 0.0, 0.0}).x(), 6378137.0, 1e-6);
  EXPECT_NEAR(geodetic_to_ecef({90.0 * kDeg, 0.0, 0.0}).z(), 6356752.314245, 1e-5);
  EXPECT_NEAR(geodetic_to_ecef({-90.0 * kDeg, 0.0, 100.0}).z(), -6356852.314245, 1e-5);
}

TEST(Frames, GeodeticEcefRoundTrip) {
  for (const auto& p : kPlaces) {
    const Geodetic g{p.lat_deg * kDeg, p.lon_deg * kDeg, p.h_m};
    const Geodetic back = ecef_to_geodetic(geodetic_to_ecef(g));
    EXPECT_NEAR(back.lat_rad, g.lat_rad, 1e-12) << p.lat_deg;
    EXPECT_NEAR(back.lon_rad, g.lon_rad, 1e-12) << p.lon_deg;
    EXPECT_NEAR(back.height_m, g.height_m, 1e-6) << p.h_m;
  }
}

TEST(Frames, EcefToGeodeticAtPolesAndEquator) {
  // Exactly on the axis: latitude +-90, height above the polar radius.
  const Geodetic np = ecef_to_geodetic(Ecef(0.0, 0.0, 6356752.314245 + 1234.5));
  EXPECT_NEAR(np.lat_rad, 90.0 * kDeg, 1e-12);
  EXPECT_NEAR(np.height_m, 1234.5, 1e-5);
  const Geodetic sp = ecef_to_geodetic(Ecef(0.0, 0.0, -6356752.314245 + 10.0));
  EXPECT_NEAR(sp.lat_rad, -90.0 * kDeg, 1e-12);
  EXPECT_NEAR(sp.height_m, -10.0, 1e-5);
  // On the equator: latitude 0, longitude from atan2, height = r - a.
  const Geodetic eq = ecef_to_geodetic(Ecef(0.0, -(6378137.0 + 500.0), 0.0));
  EXPECT_NEAR(eq.lat_rad, 0.0, 1e-14);
  EXPECT_NEAR(eq.lon_rad, -90.0 * kDeg, 1e-14);
  EXPECT_NEAR(eq.height_m, 500.0, 1e-6);
  // Inside the Earth (negative heights of several km) and at GEO altitude.
  const Ecef deep = closed_form_ecef(40.0 * kDeg, -3.0 * kDeg, -8000.0);
  EXPECT_NEAR(ecef_to_geodetic(deep).height_m, -8000.0, 1e-6);
  EXPECT_NEAR(ecef_to_geodetic(deep).lat_rad, 40.0 * kDeg, 1e-12);
  const Ecef geo = closed_form_ecef(0.0, 105.0 * kDeg, 35786e3);
  EXPECT_NEAR(ecef_to_geodetic(geo).height_m, 35786e3, 1e-5);
}

TEST(Frames, RotationIsOrthonormalWithRowsEnu) {
  for (const auto& p : kPlaces) {
    const double lat = p.lat_deg * kDeg, lon = p.lon_deg * kDeg;
    if (std::fabs(p.lat_deg) > 89.99) continue;  // finite differences degenerate at the pole
    const Eigen::Matrix3d r = ecef_to_enu_rotation(lat, lon);
    EXPECT_LT((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
    EXPECT_NEAR(r.determinant(), 1.0, 1e-14);  // right-handed E, N, U
    const LocalAxes a = axes_by_differences(lat, lon, p.h_m);
    EXPECT_LT((r.row(0).transpose() - a.e).norm(), 1e-7);
    EXPECT_LT((r.row(1).transpose() - a.n).norm(), 1e-7);
    EXPECT_LT((r.row(2).transpose() - a.u).norm(), 1e-7);
  }
}

TEST(Frames, EnuOfKnownOffsets) {
  for (const auto& p : kPlaces) {
    if (std::fabs(p.lat_deg) > 89.99 || p.h_m > 1e6) continue;
    const double lat = p.lat_deg * kDeg, lon = p.lon_deg * kDeg;
    const Ecef origin = closed_form_ecef(lat, lon, p.h_m);
    const LocalAxes a = axes_by_differences(lat, lon, p.h_m);
    const Eigen::Vector3d north = ecef_to_enu(origin + 100.0 * a.n, origin);
    EXPECT_NEAR(north.x(), 0.0, 1e-3);
    EXPECT_NEAR(north.y(), 100.0, 1e-3);
    EXPECT_NEAR(north.z(), 0.0, 1e-3);
    const Eigen::Vector3d mixed = ecef_to_enu(origin + 50.0 * a.e - 30.0 * a.n + 20.0 * a.u, origin);
    EXPECT_LT((mixed - Eigen::Vector3d(50.0, -30.0, 20.0)).norm(), 1e-3);
    // A point 100 m higher on the same normal is straight up.
    const Eigen::Vector3d up = ecef_to_enu(closed_form_ecef(lat, lon, p.h_m + 100.0), origin);
    EXPECT_LT((up - Eigen::Vector3d(0.0, 0.0, 100.0)).norm(), 1e-6);
    // Inverse.
    const Ecef back = enu_to_ecef(Eigen::Vector3d(12.0, -7.0, 3.5), origin);
    EXPECT_LT((back - (origin + 12.0 * a.e - 7.0 * a.n + 3.5 * a.u)).norm(), 1e-3);
    EXPECT_LT((ecef_to_enu(back, origin) - Eigen::Vector3d(12.0, -7.0, 3.5)).norm(), 1e-9);
  }
}

TEST(Frames, AzimuthElevation) {
  for (const auto& p : kPlaces) {
    if (std::fabs(p.lat_deg) > 89.99 || p.h_m > 1e6) continue;
    const Geodetic g{p.lat_deg * kDeg, p.lon_deg * kDeg, p.h_m};
    const Ecef rx = closed_form_ecef(g.lat_rad, g.lon_rad, g.height_m);
    const LocalAxes a = axes_by_differences(g.lat_rad, g.lon_rad, g.height_m);
    const double d = 20200e3;
    const AzEl zen = azimuth_elevation(rx, g, rx + d * a.u);
    EXPECT_NEAR(zen.elevation_rad, 90.0 * kDeg, 1e-6);
    const AzEl east = azimuth_elevation(rx, g, rx + d * a.e);
    EXPECT_NEAR(east.elevation_rad, 0.0, 1e-7);
    EXPECT_NEAR(east.azimuth_rad, 90.0 * kDeg, 1e-7);
    const AzEl north45 = azimuth_elevation(rx, g, rx + d * (a.n + a.u).normalized());
    EXPECT_NEAR(north45.elevation_rad, 45.0 * kDeg, 1e-7);
    EXPECT_NEAR(angle_diff(north45.azimuth_rad, 0.0), 0.0, 1e-7);
    const AzEl south = azimuth_elevation(rx, g, rx + d * (-a.n + 0.2 * a.u).normalized());
    EXPECT_NEAR(south.azimuth_rad, 180.0 * kDeg, 1e-7);
    EXPECT_NEAR(south.elevation_rad, std::atan(0.2), 1e-7);
    // West, slightly below the horizon: azimuth 270 in [0, 360), negative elevation.
    const AzEl west = azimuth_elevation(rx, g, rx + d * (-a.e - 0.1 * a.u).normalized());
    EXPECT_NEAR(west.azimuth_rad, 270.0 * kDeg, 1e-7);
    EXPECT_NEAR(west.elevation_rad, -std::atan(0.1), 1e-7);
    // North-west (just west of north): azimuth near 360, never negative.
    const AzEl nw = azimuth_elevation(rx, g, rx + d * (a.n - 0.01 * a.e + a.u).normalized());
    EXPECT_GE(nw.azimuth_rad, 0.0);
    EXPECT_LT(nw.azimuth_rad, 2 * kPi);
    EXPECT_NEAR(angle_diff(nw.azimuth_rad, -std::atan(0.01)), 0.0, 1e-7);
  }
}

TEST(Frames, AzimuthStaysBelowTwoPi) {
  // Documented range [0, 2 pi). A satellite a hair west of due north (east component -1e-16 of the
  // unit line of sight) has atan2 = -1e-16, and -1e-16 + 2 pi rounds to exactly 2 pi.
  const Geodetic g{0.0, 0.0, 0.0};
  const Ecef rx(6378137.0, 0.0, 0.0);  // E = +y, N = +z, U = +x
  const AzEl a = azimuth_elevation(rx, g, rx + Ecef(0.0, -1e-9, 1e7));
  EXPECT_GE(a.azimuth_rad, 0.0);
  EXPECT_LT(a.azimuth_rad, 2 * kPi) << "azimuth " << a.azimuth_rad;
  EXPECT_NEAR(angle_diff(a.azimuth_rad, 0.0), 0.0, 1e-12);
}

}  // namespace
}  // namespace urbantoll::gnss
