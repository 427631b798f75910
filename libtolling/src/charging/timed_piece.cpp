// Interpolation along a timed piece.
#include "tolling/charging/timed_piece.hpp"

#include <cmath>

namespace urbantoll::charging {

void append_step(std::span<const map::PathPiece> pieces, std::int64_t t0_ns, std::int64_t t1_ns,
                 const TimedPiece& like, std::vector<TimedPiece>& out) {
  if (pieces.empty()) return;
  double length_m = 0.0;
  for (const map::PathPiece& p : pieces) length_m += p.length_m();
  const auto at = [&](double s_m) {
    const double f = length_m > 0.0 ? s_m / length_m : 1.0;
    return t0_ns + static_cast<std::int64_t>(std::llround(static_cast<double>(t1_ns - t0_ns) * f));
  };
  double s_m = 0.0;
  for (const map::PathPiece& p : pieces) {
    TimedPiece t = like;
    t.piece = p;
    t.start_ns = at(s_m);
    s_m += p.length_m();
    t.end_ns = at(s_m);
    out.push_back(t);
  }
  out.back().end_ns = t1_ns;
}

std::int64_t time_at_ns(const TimedPiece& p, double s_m) {
  const double len = p.piece.length_m();
  if (!(s_m > 0.0) || !(len > 0.0)) return p.start_ns;
  if (s_m >= len) return p.end_ns;
  return p.start_ns +
         static_cast<std::int64_t>(std::llround(static_cast<double>(p.end_ns - p.start_ns) * s_m / len));
}

TimedPiece sub_piece(const TimedPiece& p, double a_m, double b_m) {
  const double len = p.piece.length_m();
  const double dir = p.piece.to_along_m >= p.piece.from_along_m ? 1.0 : -1.0;
  TimedPiece q = p;
  q.piece.from_along_m = a_m <= 0.0 ? p.piece.from_along_m : p.piece.from_along_m + dir * a_m;
  q.piece.to_along_m = b_m >= len ? p.piece.to_along_m : p.piece.from_along_m + dir * b_m;
  q.start_ns = time_at_ns(p, a_m);
  q.end_ns = time_at_ns(p, b_m);
  return q;
}

}  // namespace urbantoll::charging
