// Money in integer minor units: the amount for a distance at a per-km rate, rounded half-up, the
// one rounding rule of the charging (each charge record is rounded once, then summed).
#pragma once

#include <cstdint>

namespace urbantoll::tariff {

/// round_half_up(distance_m * minor_per_km / 1000). Throws std::invalid_argument for a negative or
/// non-finite distance or a negative rate. Exact for distances below 1e9 m at rates below 1e6.
std::int64_t amount_minor(double distance_m, std::int64_t minor_per_km);

}  // namespace urbantoll::tariff
