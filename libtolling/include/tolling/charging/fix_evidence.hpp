// The evidence test of one fix: which of the thresholds (protection level, map-matching margin,
// satellites used, Urban Trench line-of-sight count) it misses; a fix missing none is good.
#pragma once

#include <cstdint>

#include "tolling/charging/charge_fix.hpp"
#include "tolling/charging/charging_options.hpp"

namespace urbantoll::charging {

/// The criteria a fix can miss, as bits of FixEvidence::failed.
enum Criterion : std::uint8_t { kHpl = 1, kMargin = 2, kNsat = 4, kTrenchLos = 8 };
/// The names used in detail_json's "evidence" counts.
const char* criterion_name(Criterion c);
inline constexpr Criterion kCriteria[] = {kHpl, kMargin, kNsat, kTrenchLos};

struct FixEvidence {
  std::uint8_t failed = 0;  // Criterion bits
  bool good() const { return failed == 0; }
};

FixEvidence assess(const ChargeFix& fix, const ChargingOptions& options);

/// The along-track position uncertainty [m] of a fix for lower_bound: its HPL, or
/// options.unknown_uncertainty_m when it has none.
double position_uncertainty_m(const ChargeFix& fix, const ChargingOptions& options);

}  // namespace urbantoll::charging
