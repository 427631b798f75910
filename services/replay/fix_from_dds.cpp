#include "replay/fix_from_dds.hpp"

#include <sstream>
#include <string>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"

namespace urbantoll::replay {

std::uint32_t SegmentNumbers::key_of(const std::string& id) {
  const auto [it, inserted] = keys_.try_emplace(id, static_cast<std::uint32_t>(names_.size()));
  if (inserted) names_.push_back(id);
  return it->second;
}

gnss::Fix fix_from_dds(const dds::PositionFix& in, std::uint32_t road_key) {
  gnss::Fix f;
  f.gps_time_valid = in.gps_week() >= 0;
  f.stamp_s = in.stamp_s();
  if (f.gps_time_valid) f.time = gnss::GpsTime::from_week_tow(in.gps_week(), in.gps_tow_s());
  f.status = in.status() <= static_cast<std::uint8_t>(gnss::FixStatus::Rejected)
                 ? static_cast<gnss::FixStatus>(in.status())
                 : gnss::FixStatus::None;
  f.mode = in.mode() <= static_cast<std::uint8_t>(gnss::SolveMode::Track)
               ? static_cast<gnss::SolveMode>(in.mode())
               : gnss::SolveMode::Spp;
  f.position_m = Eigen::Vector3d(in.x_m(), in.y_m(), in.z_m());
  f.geodetic.lat_rad = in.lat_deg() * gnss::kDegToRad;
  f.geodetic.lon_rad = in.lon_deg() * gnss::kDegToRad;
  f.geodetic.height_m = in.height_m();
  if (f.has_position()) {
    const Eigen::Matrix3d r = gnss::ecef_to_enu_rotation(f.geodetic.lat_rad, f.geodetic.lon_rad);
    f.velocity_mps = r.transpose() * Eigen::Vector3d(in.vel_e_mps(), in.vel_n_mps(), in.vel_u_mps());
  }
  f.hpl_m = in.hpl_m();
  f.vpl_m = in.vpl_m();
  f.satellites_used = in.satellites_used();
  f.satellites_in = in.satellites_in();
  std::istringstream excluded(in.excluded().to_string());
  std::string token;
  while (excluded >> token) {
    if (f.excluded_sats.size() >= f.excluded_sats.capacity()) break;
    if (const auto sat = gnss::SatId::parse(token)) f.excluded_sats.push_back(*sat);
  }
  f.excluded = static_cast<int>(f.excluded_sats.size());
  if (in.road_state() <= static_cast<std::uint8_t>(gnss::RoadState::Matched))
    f.road.state = static_cast<gnss::RoadState>(in.road_state());
  f.road.key = road_key;
  f.road.along_m = in.along_m();
  f.road.lateral_m = in.lateral_m();
  f.road.margin = in.road_margin();
  return f;
}

}  // namespace urbantoll::replay
