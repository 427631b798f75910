// The column lists of the fixes and charges tables, in FixRecord and ChargeRecord order: the same
// on both engines (docs/store.md).
#pragma once

namespace urbantoll::store {

inline constexpr int kChargeColumnCount = 16;
inline constexpr const char* kChargeColumns =
    "vehicle, zone, trip, start_ns, end_ns, distance_m, amount_minor, currency, evidence, status, band, "
    "vehicle_class, detail_json, chain_index, prev_hash, hash";
inline constexpr int kFixColumnCount = 27;
inline constexpr const char* kFixColumns =
    "vehicle, time_ns, seq, week, tow, stamp, x, y, z, lat, lon, h, vel_e, vel_n, vel_u, status, mode, hpl, "
    "vpl, nsat, nsat_in, excluded, road, segment, along_m, lateral_m, road_margin";

}  // namespace urbantoll::store
