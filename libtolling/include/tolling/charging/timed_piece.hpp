// A timed piece of a driven path: a stretch along one segment with the GPS times at its two ends
// (time linear in distance in between) and the evidence of the fixes it was measured between.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tolling/charging/charge_record.hpp"
#include "tolling/map/road_network.hpp"

namespace urbantoll::charging {

struct TimedPiece {
  map::PathPiece piece;
  std::int64_t start_ns = 0, end_ns = 0;          // GPS ns at from_along_m and at to_along_m
  Evidence evidence = Evidence::Good;             // Good, Degraded or Bridged
  std::uint64_t step = 0;                         // the step (fix pair) it belongs to, from 1 per builder
  std::uint8_t failed_start = 0, failed_end = 0;  // Criterion bits missed by the step's two fixes
  double uncertainty_m = 0.0;  // the larger position uncertainty of the step's two fixes (lower_bound)
};

/// Appends the pieces of one step driven between two fixes at t0_ns and t1_ns, timed linearly in
/// distance along them (the last one ending exactly at t1_ns), each with `like`'s evidence, step,
/// failed criteria and uncertainty. Nothing for no pieces.
void append_step(std::span<const map::PathPiece> pieces, std::int64_t t0_ns, std::int64_t t1_ns,
                 const TimedPiece& like, std::vector<TimedPiece>& out);

/// GPS ns at distance s_m from the piece's start (clamped to the piece), linear in distance.
std::int64_t time_at_ns(const TimedPiece& p, double s_m);
/// The part of `p` from distance a_m to b_m from its start (0 <= a_m <= b_m <= length), with the
/// interpolated along positions and times; the ends at 0 and at the length are p's own, exactly.
TimedPiece sub_piece(const TimedPiece& p, double a_m, double b_m);

}  // namespace urbantoll::charging
