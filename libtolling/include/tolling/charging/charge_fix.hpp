// What the charging needs of one fix: when, where on the road network (matched segment and
// position along it) and how well it is backed (protection level, margin, satellites, trench LOS).
#pragma once

#include <cstdint>
#include <limits>
#include <optional>

namespace urbantoll::charging {

struct ChargeFix {
  std::int64_t time_ns = 0;              // GPS time ns since 1980-01-06 (store::FixRecord::time_ns)
  std::uint64_t seq = 0;                 // the epoch's sequence number, as sent (reported, not used to order)
  bool valid = false;                    // the solver gave a position (status not none/rejected)
  std::optional<std::uint32_t> segment;  // key of the matched segment in the RoadNetwork, if matched
  double along_m = 0.0;                  // from the segment's from end
  double lateral_m = 0.0;                // right of the centre line
  double lat_deg = 0.0, lon_deg = 0.0;
  double hpl_m = 0.0;        // horizontal protection level; <= 0 or non-finite: unknown
  double road_margin = 0.0;  // the map matcher's best-vs-second lead (infinite: single candidate)
  int nsat = 0;              // satellites used
  int trench_los = -1;       // satellites judged line-of-sight by the Urban Trench; -1 unknown
  /// Horizontal speed from the tracking filter (Doppler) [m/s]; NaN when unknown (no track mode).
  double speed_mps = std::numeric_limits<double>::quiet_NaN();
  /// Its horizontal velocity, east and north [m/s]; NaN when unknown.
  double vel_e_mps = std::numeric_limits<double>::quiet_NaN();
  double vel_n_mps = std::numeric_limits<double>::quiet_NaN();
};

}  // namespace urbantoll::charging
