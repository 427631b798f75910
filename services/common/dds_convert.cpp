#include "common/dds_convert.hpp"

#include <cmath>

#include "gnss/core/constants.hpp"

namespace urbantoll::service {

const char* to_string(EpochRejection r) {
  switch (r) {
    case EpochRejection::None:
      return "none";
    case EpochRejection::BadVehicleId:
      return "bad_vehicle_id";
    case EpochRejection::BadSatellite:
      return "bad_satellite";
    case EpochRejection::BadRange:
      return "bad_range";
    case EpochRejection::BadTime:
      return "bad_time";
    case EpochRejection::Duplicate:
      return "duplicate";
    case EpochRejection::OutOfOrder:
      return "out_of_order";
    case EpochRejection::TimeOutOfWindow:
      return "time_out_of_window";
    case EpochRejection::UnknownVehicle:
      return "unknown_vehicle";
    case EpochRejection::WriterMismatch:
      return "writer_mismatch";
    case EpochRejection::VehicleLimit:
      return "vehicle_limit";
    case EpochRejection::ImplausibleSatellite:
      return "implausible_satellite";
  }
  return "?";
}

bool valid_vehicle_id(const std::string& id) {
  if (id.empty() || id.size() > 32) return false;
  for (char c : id) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                    c == '_' || c == '-' || c == ':';
    if (!ok) return false;
  }
  return true;
}

double gps_seconds(const gnss::GpsTime& t) { return static_cast<double>(t.whole_seconds()) + t.fraction_s(); }

gnss::GpsTime from_gps_seconds(double s) {
  const double whole = std::floor(s);
  return gnss::GpsTime::from_seconds(static_cast<std::int64_t>(whole), s - whole);
}

void to_dds(const std::string& vehicle_id, unsigned long long sequence, const gnss::ObsEpoch& epoch,
            double sent_time_s, dds::GnssEpoch& out) {
  out.vehicle_id(vehicle_id);
  out.sequence_number(sequence);
  if (epoch.gps_time_valid) {
    out.gps_week(epoch.time.week());
    out.gps_tow_s(epoch.time.tow_s());
  } else {
    out.gps_week(-1);
    out.gps_tow_s(epoch.stamp_s);
  }
  out.stamp_s(epoch.stamp_s);
  out.sent_time_s(sent_time_s);
  auto& sats = out.sats();
  sats.clear();
  sats.reserve(epoch.sats.size());
  for (const auto& o : epoch.sats) {
    dds::SatObs s;
    s.system(static_cast<std::uint8_t>(o.sat.system));
    s.prn(o.sat.prn);
    s.pseudorange_m(o.pseudorange_m);
    s.carrier_cycles(o.carrier_cycles);
    s.doppler_hz(o.doppler_hz);
    s.cn0_dbhz(static_cast<float>(o.cn0_dbhz));
    s.lli(o.lli);
    s.glonass_channel(static_cast<char>(o.glonass_channel));
    s.has_sat_position(o.has_sat_position);
    s.corrected(o.corrected);
    s.sat_x_m(o.sat_position_m.x());
    s.sat_y_m(o.sat_position_m.y());
    s.sat_z_m(o.sat_position_m.z());
    s.range_variance_m2(static_cast<float>(o.range_variance_m2));
    sats.push_back(s);
  }
  out.odom().valid(false);
}

EpochRejection from_dds(const dds::GnssEpoch& in, gnss::ObsEpoch& out) {
  const std::string id = in.vehicle_id().to_string();
  if (!valid_vehicle_id(id)) return EpochRejection::BadVehicleId;
  if (!std::isfinite(in.gps_tow_s()) || !std::isfinite(in.stamp_s())) return EpochRejection::BadTime;
  out = gnss::ObsEpoch{};
  if (in.gps_week() >= 0) {
    if (in.gps_week() < kMinGpsWeek || in.gps_week() > 10000 || in.gps_tow_s() < 0.0 ||
        in.gps_tow_s() >= 604800.0)
      return EpochRejection::BadTime;
    // The time of week travels as one double (ulp 7e-12 s at 5e5 s): round its fraction to the
    // nanosecond so that the epoch time is the one the publisher's reader produced, to ~1e-16 s.
    const double whole = std::floor(in.gps_tow_s());
    const double frac = std::round((in.gps_tow_s() - whole) * 1e9) / 1e9;
    out.time = gnss::GpsTime::from_week_tow(in.gps_week(), whole) + frac;
    out.gps_time_valid = true;
    out.stamp_s = in.gps_tow_s();
  } else {
    // A data-set stamp counts seconds from a start of its own (smartLoc: the drive's start):
    // never negative. Its upper bound depends on the server clock (EpochProcessor).
    if (in.stamp_s() < 0.0) return EpochRejection::BadTime;
    out.gps_time_valid = false;
    out.stamp_s = in.stamp_s();
    out.time = from_gps_seconds(in.stamp_s());
  }
  if (in.sats().size() > gnss::kMaxSatsPerEpoch) return EpochRejection::BadSatellite;
  std::uint64_t seen[gnss::kMaxSatIndex / 64] = {};  // one bit per satellite index
  for (const auto& s : in.sats()) {
    if (s.system() >= gnss::kSystemCount || s.prn() < 1 || s.prn() > gnss::kMaxPrn)
      return EpochRejection::BadSatellite;
    gnss::SatObservation o;
    o.sat = gnss::SatId{static_cast<gnss::GnssSystem>(s.system()), s.prn()};
    const int idx = o.sat.index();
    if (seen[idx / 64] & (1ull << (idx % 64))) return EpochRejection::BadSatellite;  // duplicate
    seen[idx / 64] |= 1ull << (idx % 64);
    if (!std::isfinite(s.pseudorange_m()) || !std::isfinite(s.carrier_cycles()) ||
        !std::isfinite(s.doppler_hz()) || !std::isfinite(s.cn0_dbhz()) || s.pseudorange_m() < 0.0 ||
        s.pseudorange_m() > 1.0e8 || std::fabs(s.doppler_hz()) > 1.0e5 || s.cn0_dbhz() < 0.0 ||
        s.cn0_dbhz() > 100.0)
      return EpochRejection::BadRange;
    o.pseudorange_m = s.pseudorange_m();
    o.carrier_cycles = s.carrier_cycles();
    o.doppler_hz = s.doppler_hz();
    o.cn0_dbhz = s.cn0_dbhz();
    o.lli = s.lli();
    o.glonass_channel = static_cast<std::int8_t>(s.glonass_channel());
    o.has_sat_position = s.has_sat_position();
    o.corrected = s.corrected();
    if (o.has_sat_position) {
      o.sat_position_m = Eigen::Vector3d(s.sat_x_m(), s.sat_y_m(), s.sat_z_m());
      const double r = o.sat_position_m.norm();
      if (!o.sat_position_m.allFinite() || r < 1.0e7 || r > 1.0e8) return EpochRejection::BadRange;
      o.range_variance_m2 = std::isfinite(s.range_variance_m2()) ? s.range_variance_m2() : 0.0;
    }
    out.sats.push_back(o);
  }
  return EpochRejection::None;
}

void to_dds(const gnss::KeplerEphemeris& e, dds::BroadcastEphemeris& out) {
  out = dds::BroadcastEphemeris{};
  out.system(static_cast<std::uint8_t>(e.sat.system));
  out.prn(e.sat.prn);
  out.issue_of_data(static_cast<std::uint32_t>(e.iode));
  out.reference_time_s(static_cast<std::uint32_t>(std::llround(gps_seconds(e.toe))));
  out.glonass(false);
  out.week(e.week);
  out.toc_gps_s(gps_seconds(e.toc));
  out.toe_gps_s(gps_seconds(e.toe));
  out.toe_sow(e.toe_sow);
  out.af0_s(e.af0_s);
  out.af1_sps(e.af1_sps);
  out.af2_sps2(e.af2_sps2);
  out.iodc(e.iodc);
  out.crs_m(e.crs_m);
  out.crc_m(e.crc_m);
  out.cus_rad(e.cus_rad);
  out.cuc_rad(e.cuc_rad);
  out.cis_rad(e.cis_rad);
  out.cic_rad(e.cic_rad);
  out.delta_n_radps(e.delta_n_radps);
  out.m0_rad(e.m0_rad);
  out.e(e.e);
  out.sqrt_a_sqrtm(e.sqrt_a_sqrtm);
  out.omega0_rad(e.omega0_rad);
  out.i0_rad(e.i0_rad);
  out.omega_rad(e.omega_rad);
  out.omega_dot_radps(e.omega_dot_radps);
  out.idot_radps(e.idot_radps);
  out.tgd0_s(e.tgd_s[0]);
  out.tgd1_s(e.tgd_s[1]);
  out.health(e.health);
  out.accuracy_m(e.accuracy_m);
  out.fit_interval_h(e.fit_interval_h);
  out.transmission_sow(e.transmission_sow);
  out.data_sources(e.data_sources);
}

void to_dds(const gnss::GlonassEphemeris& e, dds::BroadcastEphemeris& out) {
  out = dds::BroadcastEphemeris{};
  out.system(static_cast<std::uint8_t>(gnss::GnssSystem::Glonass));
  out.prn(e.sat.prn);
  out.glonass(true);
  const double toe = gps_seconds(e.toe);
  out.issue_of_data(static_cast<std::uint32_t>(std::fmod(toe, 86400.0)));
  out.reference_time_s(static_cast<std::uint32_t>(std::llround(toe)));
  out.toc_gps_s(toe);
  out.toe_gps_s(toe);
  out.frame_time_s(e.frame_time_s);
  out.pos_x_m(e.position_m.x());
  out.pos_y_m(e.position_m.y());
  out.pos_z_m(e.position_m.z());
  out.vel_x_mps(e.velocity_mps.x());
  out.vel_y_mps(e.velocity_mps.y());
  out.vel_z_mps(e.velocity_mps.z());
  out.acc_x_mps2(e.acceleration_mps2.x());
  out.acc_y_mps2(e.acceleration_mps2.y());
  out.acc_z_mps2(e.acceleration_mps2.z());
  out.tau_n_s(e.tau_n_s);
  out.gamma_n(e.gamma_n);
  out.frequency_number(e.frequency_number);
  out.health(e.health);
  out.age_days(e.age_days);
}

bool from_dds(const dds::BroadcastEphemeris& in, gnss::KeplerEphemeris& k, gnss::GlonassEphemeris& g,
              bool& is_glonass, std::string& error) {
  if (in.system() >= gnss::kSystemCount || in.prn() < 1 || in.prn() > gnss::kMaxPrn) {
    error = "satellite out of range";
    return false;
  }
  const gnss::SatId sat{static_cast<gnss::GnssSystem>(in.system()), in.prn()};
  if (!std::isfinite(in.toe_gps_s()) || !std::isfinite(in.toc_gps_s()) || in.toe_gps_s() < 0) {
    error = "bad reference time";
    return false;
  }
  is_glonass = in.glonass();
  if (is_glonass != (sat.system == gnss::GnssSystem::Glonass)) {
    error = "GLONASS flag does not match the system";
    return false;
  }
  if (is_glonass) {
    g = gnss::GlonassEphemeris{};
    g.sat = sat;
    g.toe = from_gps_seconds(in.toe_gps_s());
    g.frame_time_s = in.frame_time_s();
    g.position_m = Eigen::Vector3d(in.pos_x_m(), in.pos_y_m(), in.pos_z_m());
    g.velocity_mps = Eigen::Vector3d(in.vel_x_mps(), in.vel_y_mps(), in.vel_z_mps());
    g.acceleration_mps2 = Eigen::Vector3d(in.acc_x_mps2(), in.acc_y_mps2(), in.acc_z_mps2());
    g.tau_n_s = in.tau_n_s();
    g.gamma_n = in.gamma_n();
    g.frequency_number = in.frequency_number();
    g.health = in.health();
    g.age_days = in.age_days();
    const double r = g.position_m.norm();
    if (!g.position_m.allFinite() || !g.velocity_mps.allFinite() || r < 1.5e7 || r > 3.0e7) {
      error = "GLONASS state vector out of range";
      return false;
    }
    return true;
  }
  k = gnss::KeplerEphemeris{};
  k.sat = sat;
  k.toc = from_gps_seconds(in.toc_gps_s());
  k.toe = from_gps_seconds(in.toe_gps_s());
  k.toe_sow = in.toe_sow();
  k.week = in.week();
  k.af0_s = in.af0_s();
  k.af1_sps = in.af1_sps();
  k.af2_sps2 = in.af2_sps2();
  k.iode = in.issue_of_data();
  k.iodc = in.iodc();
  k.crs_m = in.crs_m();
  k.crc_m = in.crc_m();
  k.cus_rad = in.cus_rad();
  k.cuc_rad = in.cuc_rad();
  k.cis_rad = in.cis_rad();
  k.cic_rad = in.cic_rad();
  k.delta_n_radps = in.delta_n_radps();
  k.m0_rad = in.m0_rad();
  k.e = in.e();
  k.sqrt_a_sqrtm = in.sqrt_a_sqrtm();
  k.omega0_rad = in.omega0_rad();
  k.i0_rad = in.i0_rad();
  k.omega_rad = in.omega_rad();
  k.omega_dot_radps = in.omega_dot_radps();
  k.idot_radps = in.idot_radps();
  k.tgd_s = {in.tgd0_s(), in.tgd1_s()};
  k.health = in.health();
  k.accuracy_m = in.accuracy_m();
  k.fit_interval_h = in.fit_interval_h();
  k.transmission_sow = in.transmission_sow();
  k.data_sources = in.data_sources();
  if (!(k.e >= 0.0 && k.e < 1.0) || !(k.sqrt_a_sqrtm > 1000.0 && k.sqrt_a_sqrtm < 10000.0) ||
      !std::isfinite(k.m0_rad) || !std::isfinite(k.af0_s)) {
    error = "Kepler elements out of range";
    return false;
  }
  return true;
}

void to_dds(const gnss::KlobucharCoefficients& k, gnss::GnssSystem system, int leap_seconds,
            dds::IonosphereCoefficients& out) {
  out.system(static_cast<std::uint8_t>(system));
  for (int i = 0; i < 4; ++i) {
    out.alpha()[i] = k.alpha[i];
    out.beta()[i] = k.beta[i];
  }
  out.leap_seconds(leap_seconds);
}

bool from_dds(const dds::IonosphereCoefficients& in, gnss::KlobucharCoefficients& k,
              gnss::GnssSystem& system) {
  if (in.system() != static_cast<std::uint8_t>(gnss::GnssSystem::Gps) &&
      in.system() != static_cast<std::uint8_t>(gnss::GnssSystem::Beidou))
    return false;
  system = static_cast<gnss::GnssSystem>(in.system());
  for (int i = 0; i < 4; ++i) {
    if (!std::isfinite(in.alpha()[i]) || !std::isfinite(in.beta()[i])) return false;
    k.alpha[i] = in.alpha()[i];
    k.beta[i] = in.beta()[i];
  }
  k.valid = true;
  return true;
}

namespace {
/// The road match of a fix: segment, along and lateral only when matched.
void to_dds_road(const gnss::RoadMatch& m, std::string_view segment_id, dds::PositionFix& out) {
  constexpr std::size_t kMaxSegmentId = 48;  // string<48> in the IDL
  const bool matched = m.state == gnss::RoadState::Matched;
  out.road_state(static_cast<std::uint8_t>(m.state));
  out.segment_id(matched ? std::string(segment_id.substr(0, kMaxSegmentId)) : std::string());
  out.along_m(matched ? m.along_m : 0.0);
  out.lateral_m(matched ? m.lateral_m : 0.0);
  out.road_margin(matched ? m.margin : 0.0);
}
}  // namespace

void to_dds(const std::string& vehicle_id, unsigned long long sequence, const gnss::Fix& f,
            double epoch_sent_time_s, dds::PositionFix& out, std::string_view segment_id) {
  out.vehicle_id(vehicle_id);
  out.sequence_number(sequence);
  out.gps_week(f.gps_time_valid ? f.time.week() : -1);
  out.gps_tow_s(f.gps_time_valid ? f.time.tow_s() : f.stamp_s);
  out.stamp_s(f.stamp_s);
  out.status(static_cast<std::uint8_t>(f.status));
  out.mode(static_cast<std::uint8_t>(f.mode));
  out.x_m(f.position_m.x());
  out.y_m(f.position_m.y());
  out.z_m(f.position_m.z());
  out.lat_deg(f.geodetic.lat_rad * gnss::kRadToDeg);
  out.lon_deg(f.geodetic.lon_rad * gnss::kRadToDeg);
  out.height_m(f.geodetic.height_m);
  if (f.has_position()) {
    const Eigen::Matrix3d r = gnss::ecef_to_enu_rotation(f.geodetic.lat_rad, f.geodetic.lon_rad);
    const Eigen::Vector3d v = r * f.velocity_mps;
    out.vel_e_mps(static_cast<float>(v.x()));
    out.vel_n_mps(static_cast<float>(v.y()));
    out.vel_u_mps(static_cast<float>(v.z()));
  }
  out.hpl_m(static_cast<float>(f.hpl_m));
  out.vpl_m(static_cast<float>(f.vpl_m));
  out.satellites_used(static_cast<std::uint8_t>(f.satellites_used));
  out.satellites_in(static_cast<std::uint8_t>(f.satellites_in));
  std::string excluded;
  for (const auto& s : f.excluded_sats) {
    if (!excluded.empty()) excluded.push_back(' ');
    excluded += s.to_string();
  }
  if (excluded.size() > 255) excluded.resize(255);
  out.excluded(excluded);
  out.epoch_sent_time_s(epoch_sent_time_s);
  to_dds_road(f.road, segment_id, out);
}

}  // namespace urbantoll::service
