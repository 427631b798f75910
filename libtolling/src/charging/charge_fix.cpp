// FixRecord -> ChargeFix: the status string says whether there is a position, the segment id is
// looked up in the network.
#include "tolling/charging/charge_fix.hpp"

#include <cmath>

namespace urbantoll::charging {

ChargeFix charge_fix_from(const store::FixRecord& record, const map::RoadNetwork& network,
                          FixConversion* how) {
  ChargeFix f;
  f.time_ns = record.time_ns;
  f.seq = record.seq;
  // gnss::to_string(FixStatus): "none" and "rejected" carry no position (Fix::has_position).
  f.valid = !record.status.empty() && record.status != "none" && record.status != "rejected";
  f.along_m = record.along_m;
  f.lateral_m = record.lateral_m;
  f.lat_deg = record.lat;
  f.lon_deg = record.lon;
  f.hpl_m = record.hpl;
  f.road_margin = record.road_margin;
  f.nsat = record.nsat;
  if (f.valid && record.mode == "track") {
    f.speed_mps = std::hypot(record.vel_e, record.vel_n);
    f.vel_e_mps = record.vel_e;
    f.vel_n_mps = record.vel_n;
  }
  FixConversion result = FixConversion::Unmatched;
  if (!record.segment.empty()) {
    f.segment = network.key_of(record.segment);
    result = f.segment ? FixConversion::Matched : FixConversion::UnknownSegment;
  }
  if (how != nullptr) *how = result;
  return f;
}

}  // namespace urbantoll::charging
