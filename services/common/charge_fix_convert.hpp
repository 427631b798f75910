// A solver fix as the charging takes it (time, matched segment, evidence), the same for `solve`
// and `serve`, so offline and live charges come from identical inputs.
#pragma once

#include <cstdint>

#include "gnss/solver/position_engine.hpp"
#include "tolling/charging/charge_fix.hpp"

namespace urbantoll::service {

/// GPS time of a fix in integer ns since 1980-01-06 (store::FixRecord::time_ns's scale), or its
/// data-set stamp x 1e9 when it has no GPS time.
std::int64_t fix_time_ns(const gnss::Fix& fix);

/// The charging's view of a fix: matched only when the map-aided stage matched a segment; the
/// protection level only when an integrity check ran (valid / excluded), else unknown (0); the
/// trench's LOS count when the Urban Trench applied, else -1.
charging::ChargeFix to_charge_fix(const gnss::Fix& fix, std::uint64_t seq = 0);

}  // namespace urbantoll::service
