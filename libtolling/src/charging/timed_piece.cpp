// Interpolation along a timed piece.
#include "tolling/charging/timed_piece.hpp"

#include <cmath>

namespace urbantoll::charging {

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
