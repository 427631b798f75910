#include "sim/signal/multipath_error.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace urbantoll::sim {
namespace {

constexpr std::size_t kMaxCopies = 16;

double triangle(double x) {
  const double a = std::abs(x);
  return a < 1.0 ? 1.0 - a : 0.0;
}

struct Copies {
  std::array<double, kMaxCopies> tau{}, re{}, im{};
  std::size_t n = 0;
};

/// |C(x)|^2 for the reference path plus the copies.
double power(const Copies& c, double x) {
  double re = triangle(x);
  double im = 0.0;
  for (std::size_t k = 0; k < c.n; ++k) {
    const double r = triangle(x - c.tau[k]);
    re += c.re[k] * r;
    im += c.im[k] * r;
  }
  return re * re + im * im;
}

Copies reachable(std::span<const PathCopy> copies, double spacing_chips) {
  Copies c;
  for (const PathCopy& p : copies) {
    if (!(p.delay_chips > 0.0) || p.delay_chips >= 1.0 + spacing_chips / 2.0 || !(p.amplitude > 0.0))
      continue;
    if (c.n == kMaxCopies) break;
    c.tau[c.n] = p.delay_chips;
    c.re[c.n] = p.amplitude * std::cos(p.phase_rad);
    c.im[c.n] = p.amplitude * std::sin(p.phase_rad);
    ++c.n;
  }
  return c;
}

}  // namespace

double dll_multipath_error_chips(std::span<const PathCopy> copies, double spacing_chips) {
  const double d = spacing_chips;
  const Copies c = reachable(copies, d);
  if (c.n == 0) return 0.0;
  double tau_max = 0.0;
  for (std::size_t k = 0; k < c.n; ++k) tau_max = std::max(tau_max, c.tau[k]);
  const auto disc = [&](double e) { return power(c, e - d / 2.0) - power(c, e + d / 2.0); };
  // D < 0 when the replica is early, > 0 when late. Start from a bracket around 0 and widen it
  // up to the bound; the lock point the loop pulls into is the zero nearest 0.
  const double bound = d / 2.0 + tau_max;
  double lo = -d / 2.0, hi = d / 2.0;
  while (disc(lo) > 0.0 && lo > -bound) lo = std::max(-bound, lo - d / 2.0);
  while (disc(hi) < 0.0 && hi < bound) hi = std::min(bound, hi + d / 2.0);
  const double dlo = disc(lo), dhi = disc(hi);
  if (dlo > 0.0) return lo;  // no zero in reach: the error is at its bound
  if (dhi < 0.0) return hi;
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    if (disc(mid) < 0.0) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  return std::clamp(0.5 * (lo + hi), -bound, bound);
}

double prompt_amplitude(std::span<const PathCopy> copies) {
  double re = 1.0, im = 0.0;
  for (const PathCopy& p : copies) {
    const double r = triangle(p.delay_chips);
    re += p.amplitude * std::cos(p.phase_rad) * r;
    im += p.amplitude * std::sin(p.phase_rad) * r;
  }
  return std::sqrt(re * re + im * im);
}

}  // namespace urbantoll::sim
