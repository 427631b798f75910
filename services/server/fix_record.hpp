// A fix as the store keeps it and as DDS carries it: the two conversions, and the store key
// (the epoch time in integer nanoseconds) of an epoch.
#pragma once

#include <urbantoll.h>

#include <cstdint>

#include "gnss/obs/observation.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::server {

/// GPS nanoseconds since 1980-01-06 for an epoch with a GPS time, else its stamp in nanoseconds.
std::int64_t store_time_ns(const gnss::ObsEpoch& epoch);

store::FixRecord to_record(const dds::PositionFix& f, std::int64_t time_ns);
void to_dds(const store::FixRecord& r, dds::PositionFix& out);

}  // namespace urbantoll::server
