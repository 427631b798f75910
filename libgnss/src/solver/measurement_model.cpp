#include "gnss/solver/measurement_model.hpp"

#include <algorithm>
#include <cmath>

#include "gnss/atmosphere/klobuchar.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/time/gnss_time.hpp"

namespace urbantoll::gnss {
namespace {

constexpr double kLn10 = 2.302585092994045684;
constexpr double kSecondsPerWeek = 604800.0;

// RTKLIB's URA table: the broadcast accuracy is rounded up to the next index value.
double quantised_ura_m(double accuracy_m) {
  static constexpr double kUra[] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                    96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  for (double u : kUra)
    if (u >= accuracy_m) return u;
  return 6144.0;
}

// RTKLIB 2.4.3 varerr() + URA + code bias + model variances, with its constants: EFACT 1.5 for
// GLONASS, 3 for SBAS; err = 100 * 0.003 m; GLONASS URA 5 m; 5 m iono / 3 m tropo when off.
double rtklib_variance_m2(const Measurement& m, const WlsOptions& o, double el, double iono_m) {
  const double sin_el = std::sin(el);
  const double fact =
      m.sat.system == GnssSystem::Glonass ? 1.5 : (m.sat.system == GnssSystem::Sbas ? 3.0 : 1.0);
  double var = fact * fact * 100.0 * 100.0 * (0.003 * 0.003 + 0.003 * 0.003 / sin_el);
  const double ura = m.sat.system == GnssSystem::Glonass ? 5.0 : quantised_ura_m(m.sat_accuracy_m);
  var += ura * ura + 0.3 * 0.3;
  if (o.iono == IonoModel::None)
    var += 5.0 * 5.0;
  else
    var += (0.5 * iono_m) * (0.5 * iono_m);
  if (!o.troposphere)
    var += 3.0 * 3.0;
  else
    var += (0.3 / (sin_el + 0.1)) * (0.3 / (sin_el + 0.1));
  return var;
}

}  // namespace

double bdt_tow_s(double gps_tow_s) {
  return gps_tow_s + kBdtMinusGpst_s < 0 ? gps_tow_s + kBdtMinusGpst_s + kSecondsPerWeek
                                         : gps_tow_s + kBdtMinusGpst_s;
}

Eigen::Vector3d satellite_position_at_reception(const Measurement& m, const Eigen::Vector3d& rx_m) {
  if (m.sat_in_reception_frame) return m.sat_position_m;
  return ReceptionFrameRotation(m.sat_position_m, rx_m)(m.sat_position_m);
}

SatelliteAtReception satellite_at_reception(const Measurement& m, const Eigen::Vector3d& rx_m) {
  if (m.sat_in_reception_frame) return {m.sat_position_m, m.sat_velocity_mps};
  const ReceptionFrameRotation rot(m.sat_position_m, rx_m);
  return {rot(m.sat_position_m), rot(m.sat_velocity_mps)};
}

AzEl azimuth_elevation(const Eigen::Matrix3d& ecef_to_enu, const Eigen::Vector3d& los_unit_ecef) {
  const Eigen::Vector3d enu = ecef_to_enu * los_unit_ecef;
  AzEl ae;
  ae.azimuth_rad = std::atan2(enu.x(), enu.y());
  if (ae.azimuth_rad < 0) ae.azimuth_rad += 2 * kPi;
  if (ae.azimuth_rad >= 2 * kPi) ae.azimuth_rad = 0.0;
  ae.elevation_rad = std::asin(std::clamp(enu.z(), -1.0, 1.0));
  return ae;
}

void model_atmosphere(const Measurement& m, const WlsOptions& o, const AtmosphereSite& site,
                      PseudorangeTerms& t) {
  t.iono_m = 0.0;
  t.tropo_m = 0.0;
  if (m.atmosphere_corrected) return;
  if (o.iono == IonoModel::Klobuchar) {
    const AzEl ae{t.azimuth_rad, t.elevation_rad};
    const double f2 = m.carrier_freq_hz * m.carrier_freq_hz;
    if (m.sat.system == GnssSystem::Beidou && o.beidou_klobuchar.valid)
      t.iono_m = klobuchar_beidou_delay_m(o.beidou_klobuchar, site.bdt_tow_s, site.receiver, ae) *
                 (kFreqB1I_hz * kFreqB1I_hz) / f2;
    else
      t.iono_m = klobuchar_gps_delay_m(o.gps_klobuchar, site.gps_tow_s, site.receiver, ae) *
                 (kFreqL1_hz * kFreqL1_hz) / f2;
  }
  if (o.troposphere && site.tropo.valid && t.elevation_rad > 0.0) {
    const double sin_el = std::sin(t.elevation_rad);
    if (o.tropo_mapping == TropoMapping::Cosecant) {
      t.map_hydro = t.map_wet = 1.0 / sin_el;
    } else {
      const MappingFactors f = niell_mapping(site.tropo, sin_el);
      t.map_hydro = f.hydrostatic;
      t.map_wet = f.wet;
    }
    t.tropo_m = tropo_delay_m(site.tropo, t);
  } else {
    t.map_hydro = t.map_wet = 0.0;
  }
}

double pseudorange_variance_m2(const Measurement& m, const WlsOptions& o, double el, double iono_m) {
  if (o.weighting == WeightModel::Rtklib && m.sigma_override_m <= 0.0)
    return rtklib_variance_m2(m, o, el, iono_m);
  const double sin_el = std::max(std::sin(el), 0.05);  // floor: 3 degrees, below any usable mask
  double var = 0.0;
  switch (m.sigma_override_m > 0.0 ? WeightModel::Uniform : o.weighting) {
    case WeightModel::Rtklib:
    case WeightModel::Uniform:
      var = m.sigma_override_m > 0.0 ? m.sigma_override_m * m.sigma_override_m : o.sigma0_m * o.sigma0_m;
      break;
    case WeightModel::Elevation:
      var = 0.5 * o.sigma0_m * o.sigma0_m * (1.0 + 1.0 / sin_el);
      break;
    case WeightModel::Cn0: {
      var = o.sigma0_m * o.sigma0_m / (sin_el * sin_el);
      if (m.cn0_dbhz > 0.0) {
        const double s = o.sigma_cn0_m * std::exp(kLn10 * (o.cn0_ref_dbhz - m.cn0_dbhz) / o.cn0_decade_db);
        var += s * s;
      }
      break;
    }
  }
  if (m.prior_variance_m2 > 0.0) var += m.prior_variance_m2;
  if (o.model_variances) {
    var += o.code_bias_sigma_m * o.code_bias_sigma_m;
    var += m.sat_accuracy_m * m.sat_accuracy_m;
    if (!m.atmosphere_corrected) {
      const double iono_sigma = 0.5 * iono_m;  // the broadcast model removes ~50 % of the delay
      var += iono_sigma * iono_sigma;
      if (o.troposphere) {
        const double tropo_sigma = 0.3 / (std::sin(el) + 0.1);  // RTKLIB's ERR_SAAS = 0.3 m
        var += tropo_sigma * tropo_sigma;
      }
    }
  }
  return var;
}

double geometric_range_rate_mps(const SatelliteAtReception& s, const Eigen::Vector3d& e,
                                const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  return e.dot(s.velocity_mps - v) + kWgs84OmegaE_radps / kSpeedOfLight_mps *
                                         (s.velocity_mps.y() * p.x() + s.position_m.y() * v.x() -
                                          s.velocity_mps.x() * p.y() - s.position_m.x() * v.y());
}

}  // namespace urbantoll::gnss
