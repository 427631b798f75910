// What one trip of one vehicle came to: fixes seen and matched, metres driven and charged per
// evidence class, exempt metres, the gaps and why, the records and money (Ceres-style summary).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "tolling/charging/path_builder.hpp"

namespace urbantoll::charging {

/// Index of Good, Degraded, Bridged in the per-evidence arrays.
inline std::size_t evidence_index(Evidence e) {
  return e == Evidence::Degraded ? 1 : e == Evidence::Bridged ? 2 : 0;
}

struct TripSummary {
  std::string vehicle;
  std::string trip;                       // the trip id
  std::int64_t start_ns = 0, end_ns = 0;  // GPS ns of its first and last fix
  int fixes = 0;                          // accepted fixes (in time order, not duplicates)
  int matched = 0;                        // of which with a matched road position
  int unmatched = 0;                      // with a position but no (known) segment
  int invalid = 0;                        // without a position
  std::array<double, 3> driven_m{};       // path length per evidence (good, degraded, bridged)
  std::array<double, 3> charged_m{};      // inside zones, not exempt, with a charged band, measured
  double exempt_m = 0.0;                  // inside zones on exempt segments
  std::vector<PathGap> gaps;              // where the path is unknown and nothing was charged
  int crossings = 0;                      // zone entries and exits
  int records = 0;
  /// Zone stretches billed 0 m (a lower bound below the position uncertainty): no charge line,
  /// their count and measured metres kept here as evidence.
  int unbilled_stretches = 0;
  double unbilled_measured_m = 0.0;
  std::int64_t billed_minor = 0;  // charged + lower_bound + capped amounts
  std::int64_t held_minor = 0;    // amounts computed but held
};

}  // namespace urbantoll::charging
