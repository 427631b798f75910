#include "common/charge_fix_convert.hpp"

#include <cmath>

#include "gnss/core/constants.hpp"
#include "gnss/frames/frames.hpp"

namespace urbantoll::service {

std::int64_t fix_time_ns(const gnss::Fix& f) {
  if (!f.gps_time_valid) return std::llround(f.stamp_s * 1e9);
  return f.time.to_ns();
}

charging::ChargeFix to_charge_fix(const gnss::Fix& f, std::uint64_t seq) {
  charging::ChargeFix c;
  c.time_ns = fix_time_ns(f);
  c.seq = seq;
  c.valid = f.has_position();
  if (c.valid && f.road.state == gnss::RoadState::Matched) {
    c.segment = f.road.key;
    c.along_m = f.road.along_m;
    c.lateral_m = f.road.lateral_m;
    c.road_margin = f.road.margin;
  }
  c.lat_deg = f.geodetic.lat_rad * gnss::kRadToDeg;
  c.lon_deg = f.geodetic.lon_rad * gnss::kRadToDeg;
  const bool checked = f.status == gnss::FixStatus::Valid || f.status == gnss::FixStatus::Excluded;
  c.hpl_m = checked ? f.hpl_m : 0.0;
  c.nsat = f.satellites_used;
  c.trench_los = f.trench.state == gnss::TrenchState::Applied ? f.trench.los : -1;
  if (c.valid && f.mode == gnss::SolveMode::Track) {
    const Eigen::Vector3d v =
        gnss::ecef_to_enu_rotation(f.geodetic.lat_rad, f.geodetic.lon_rad) * f.velocity_mps;
    c.speed_mps = std::hypot(v.x(), v.y());
    c.vel_e_mps = v.x();
    c.vel_n_mps = v.y();
  }
  return c;
}

}  // namespace urbantoll::service
