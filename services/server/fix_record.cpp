#include "server/fix_record.hpp"

#include <cmath>
#include <string>

#include "gnss/map_aided/road_match.hpp"
#include "gnss/solver/position_engine.hpp"

namespace urbantoll::server {
namespace {

/// The enum value whose name is `s` (the store keeps names, DDS carries codes); `fallback` if none.
template <class Enum>
std::uint8_t code_of(const std::string& s, int count, std::uint8_t fallback) {
  for (int i = 0; i < count; ++i)
    if (s == gnss::to_string(static_cast<Enum>(i))) return static_cast<std::uint8_t>(i);
  return fallback;
}

constexpr int kFixStatusCount = static_cast<int>(gnss::FixStatus::Rejected) + 1;
constexpr int kSolveModeCount = static_cast<int>(gnss::SolveMode::Track) + 1;
constexpr int kRoadStateCount = static_cast<int>(gnss::RoadState::Matched) + 1;

}  // namespace

std::int64_t store_time_ns(const gnss::ObsEpoch& e) {
  if (!e.gps_time_valid) return std::llround(e.stamp_s * 1e9);
  return e.time.to_ns();
}

store::FixRecord to_record(const dds::PositionFix& f, std::int64_t time_ns) {
  store::FixRecord r;
  r.vehicle = f.vehicle_id().to_string();
  r.time_ns = time_ns;
  r.seq = f.sequence_number();
  r.week = f.gps_week();
  r.tow = f.gps_tow_s();
  r.stamp = f.stamp_s();
  r.x = f.x_m();
  r.y = f.y_m();
  r.z = f.z_m();
  r.lat = f.lat_deg();
  r.lon = f.lon_deg();
  r.h = f.height_m();
  r.vel_e = f.vel_e_mps();
  r.vel_n = f.vel_n_mps();
  r.vel_u = f.vel_u_mps();
  r.status = gnss::to_string(static_cast<gnss::FixStatus>(f.status()));
  r.mode = gnss::to_string(static_cast<gnss::SolveMode>(f.mode()));
  r.hpl = f.hpl_m();
  r.vpl = f.vpl_m();
  r.nsat = f.satellites_used();
  r.nsat_in = f.satellites_in();
  r.excluded = f.excluded().to_string();
  r.epoch_sent_time_s = f.epoch_sent_time_s();
  const auto state = static_cast<gnss::RoadState>(f.road_state());
  if (f.road_state() < kRoadStateCount && state != gnss::RoadState::Off) r.road = gnss::to_string(state);
  r.segment = f.segment_id().to_string();
  r.along_m = f.along_m();
  r.lateral_m = f.lateral_m();
  r.road_margin = f.road_margin();
  return r;
}

void to_dds(const store::FixRecord& r, dds::PositionFix& out) {
  out.vehicle_id(r.vehicle);
  out.sequence_number(r.seq);
  out.gps_week(r.week);
  out.gps_tow_s(r.tow);
  out.stamp_s(r.stamp);
  out.status(code_of<gnss::FixStatus>(r.status, kFixStatusCount, 0));
  out.mode(code_of<gnss::SolveMode>(r.mode, kSolveModeCount, 0));
  out.x_m(r.x);
  out.y_m(r.y);
  out.z_m(r.z);
  out.lat_deg(r.lat);
  out.lon_deg(r.lon);
  out.height_m(r.h);
  out.vel_e_mps(static_cast<float>(r.vel_e));
  out.vel_n_mps(static_cast<float>(r.vel_n));
  out.vel_u_mps(static_cast<float>(r.vel_u));
  out.hpl_m(static_cast<float>(r.hpl));
  out.vpl_m(static_cast<float>(r.vpl));
  out.satellites_used(static_cast<std::uint8_t>(r.nsat));
  out.satellites_in(static_cast<std::uint8_t>(r.nsat_in));
  out.excluded(r.excluded.size() > 255 ? r.excluded.substr(0, 255) : r.excluded);
  out.epoch_sent_time_s(r.epoch_sent_time_s);
  out.road_state(r.road.empty() ? 0 : code_of<gnss::RoadState>(r.road, kRoadStateCount, 0));
  out.segment_id(r.segment.size() > 48 ? r.segment.substr(0, 48) : r.segment);
  out.along_m(r.along_m);
  out.lateral_m(r.lateral_m);
  out.road_margin(r.road_margin);
}

}  // namespace urbantoll::server
