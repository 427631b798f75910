// Shared test helpers: files in the temp directory that remove themselves, and synthetic skies
// (a receiver at a known point, satellites on an orbit sphere at chosen azimuth/elevation).
#pragma once

#include <unistd.h>

#include <Eigen/Core>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <vector>

#include "gnss/core/constants.hpp"
#include "gnss/core/sat_id.hpp"
#include "gnss/solver/wls_options.hpp"

namespace urbantoll::test {

/// A unique path in the temp directory (`urbantoll_test_PID_N.tmp`), removed when the object dies.
class TempFile {
 public:
  /// A fresh path; nothing written yet (see write()).
  TempFile() {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("urbantoll_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".tmp");
  }
  /// A fresh file holding `content`.
  explicit TempFile(const std::string& content) : TempFile() { write(content); }
  ~TempFile() {
    std::error_code ec;
    std::filesystem::remove(path_, ec);
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string str() const { return path_.string(); }
  void write(const std::string& text) const {
    std::ofstream f(path_, std::ios::binary);
    f << text;
  }

 private:
  std::filesystem::path path_;
};

inline constexpr double kGnssOrbitRadius_m = 26560e3;  // GPS/BDS MEO, ~20 200 km altitude

/// A receiver position (WGS-84) and its local east/north/up unit vectors in ECEF.
struct Frame {
  Eigen::Vector3d rx, e, n, u;
};

inline Frame make_frame(double lat_deg, double lon_deg, double h_m) {
  const double a = gnss::kWgs84A_m, f = gnss::kWgs84F, e2 = f * (2 - f);
  const double lat = lat_deg * gnss::kDegToRad, lon = lon_deg * gnss::kDegToRad;
  const double nr = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  Frame fr;
  fr.rx = {(nr + h_m) * std::cos(lat) * std::cos(lon), (nr + h_m) * std::cos(lat) * std::sin(lon),
           (nr * (1 - e2) + h_m) * std::sin(lat)};
  fr.e = {-std::sin(lon), std::cos(lon), 0.0};
  fr.n = {-std::sin(lat) * std::cos(lon), -std::sin(lat) * std::sin(lon), std::cos(lat)};
  fr.u = {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon), std::sin(lat)};
  return fr;
}

/// The Hong Kong test site (Tsim Sha Tsui, where the UrbanNav data were recorded).
inline const Frame& hong_kong() {
  static const Frame f = make_frame(22.3, 114.18, 6.6);
  return f;
}

/// Unit vector from the receiver towards azimuth/elevation.
inline Eigen::Vector3d los_unit(const Frame& f, double az_deg, double el_deg) {
  const double az = az_deg * gnss::kDegToRad, el = el_deg * gnss::kDegToRad;
  return std::cos(el) * std::sin(az) * f.e + std::cos(el) * std::cos(az) * f.n + std::sin(el) * f.u;
}

/// Point on the orbit sphere seen from the receiver at (az, el).
inline Eigen::Vector3d satellite_at(const Frame& f, double az_deg, double el_deg,
                                    double orbit_radius_m = kGnssOrbitRadius_m) {
  const Eigen::Vector3d l = los_unit(f, az_deg, el_deg);
  const double b = f.rx.dot(l);
  const double d = -b + std::sqrt(b * b - f.rx.squaredNorm() + orbit_radius_m * orbit_radius_m);
  return f.rx + d * l;
}

/// The solver's options for synthetic ranges that carry geometry and clock only: no atmosphere
/// models, uniform weights of `sigma0_m`, no model variances.
inline gnss::WlsOptions plain_wls_options(double sigma0_m = 1.0) {
  gnss::WlsOptions o;
  o.iono = gnss::IonoModel::None;
  o.troposphere = false;
  o.weighting = gnss::WeightModel::Uniform;
  o.sigma0_m = sigma0_m;
  o.model_variances = false;
  return o;
}

/// One satellite of a synthetic sky.
struct SatSpec {
  gnss::GnssSystem sys;
  int prn;
  double az_deg, el_deg;
};
using Sky = std::vector<SatSpec>;

/// Ten GPS and three BeiDou satellites over Hong Kong (hong_kong()). With only two BeiDou
/// satellites a fault on one of them would be unidentifiable: their residual-projector rows are
/// proportional, so both normalised residuals are equal; three make the largest correlation 0.54.
inline Sky hong_kong_sky() {
  return {
      {gnss::GnssSystem::Gps, 2, 10.0, 70.0},      {gnss::GnssSystem::Gps, 5, 60.0, 35.0},
      {gnss::GnssSystem::Gps, 6, 95.0, 15.0},      {gnss::GnssSystem::Gps, 9, 130.0, 55.0},
      {gnss::GnssSystem::Gps, 12, 170.0, 25.0},    {gnss::GnssSystem::Gps, 13, 205.0, 45.0},
      {gnss::GnssSystem::Gps, 17, 250.0, 18.0},    {gnss::GnssSystem::Gps, 19, 285.0, 60.0},
      {gnss::GnssSystem::Gps, 25, 320.0, 30.0},    {gnss::GnssSystem::Gps, 29, 350.0, 12.0},
      {gnss::GnssSystem::Beidou, 7, 120.0, 80.0},  {gnss::GnssSystem::Beidou, 14, 300.0, 40.0},
      {gnss::GnssSystem::Beidou, 21, 200.0, 30.0},
  };
}

}  // namespace urbantoll::test
