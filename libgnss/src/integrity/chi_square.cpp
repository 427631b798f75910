#include "gnss/integrity/chi_square.hpp"

#include <cmath>
#include <limits>

#include "gnss/core/constants.hpp"

namespace urbantoll::gnss {
namespace {

double gamma_p_series(double a, double x) {
  double sum = 1.0 / a, term = sum;
  for (int n = 1; n < 10000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

double gamma_q_continued_fraction(double a, double x) {
  // Modified Lentz evaluation of the continued fraction for Q(a, x).
  constexpr double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::fabs(delta - 1.0) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

}  // namespace

double regularized_gamma_p(double a, double x) {
  if (x <= 0.0) return 0.0;
  if (x < a + 1.0) return gamma_p_series(a, x);
  return 1.0 - gamma_q_continued_fraction(a, x);
}

double chi_square_cdf(double x, int dof) { return regularized_gamma_p(0.5 * dof, 0.5 * x); }

double chi_square_quantile(double p, int dof) {
  if (p <= 0.0) return 0.0;
  if (p >= 1.0) return std::numeric_limits<double>::infinity();
  double lo = 0.0, hi = dof + 10.0 * std::sqrt(2.0 * dof) + 50.0;
  while (chi_square_cdf(hi, dof) < p) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-10 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double noncentral_chi_square_cdf(double x, int dof, double lambda) {
  if (x <= 0.0) return 0.0;
  if (lambda <= 0.0) return chi_square_cdf(x, dof);
  // Poisson mixture of central chi-squares, summed outward from the Poisson mode.
  const double half = 0.5 * lambda;
  const int mode = static_cast<int>(half);
  double total = 0.0;
  for (int dir = 0; dir < 2; ++dir) {
    for (int j = dir == 0 ? mode : mode - 1; j >= 0 && j < mode + 100000; j += dir == 0 ? 1 : -1) {
      const double w = std::exp(-half + j * std::log(half) - std::lgamma(j + 1.0));
      const double term = w * chi_square_cdf(x, dof + 2 * j);
      total += term;
      if (w < 1e-17 && (dir == 1 || j > mode + 10)) break;
    }
  }
  return total;
}

double noncentrality_for_missed_detection(double threshold, int dof, double p_md) {
  // Bracket, then regula falsi (Illinois variant) on the monotone CDF: ~10 evaluations to 1e-10.
  double lo = 0.0, hi = threshold + 10.0;
  double f_lo = noncentral_chi_square_cdf(threshold, dof, lo) - p_md;
  double f_hi = noncentral_chi_square_cdf(threshold, dof, hi) - p_md;
  while (f_hi > 0.0) {
    lo = hi;
    f_lo = f_hi;
    hi *= 2.0;
    f_hi = noncentral_chi_square_cdf(threshold, dof, hi) - p_md;
  }
  int side = 0;
  double mid = 0.5 * (lo + hi);
  for (int i = 0; i < 100 && hi - lo > 1e-10 * hi; ++i) {
    mid = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double f_mid = noncentral_chi_square_cdf(threshold, dof, mid) - p_md;
    if (f_mid == 0.0) return mid;
    if (f_mid > 0.0) {
      lo = mid;
      f_lo = f_mid;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = mid;
      f_hi = f_mid;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  return mid;
}

double normal_quantile(double p) {
  // Acklam's rational approximation refined by one Halley step on erfc.
  if (p <= 0.0) return -std::numeric_limits<double>::infinity();
  if (p >= 1.0) return std::numeric_limits<double>::infinity();
  static constexpr double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                 1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                 6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                 -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                 3.754408661907416e+00};
  double x;
  if (p < 0.02425) {
    const double q = std::sqrt(-2 * std::log(p));
    x = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else if (p > 1 - 0.02425) {
    const double q = std::sqrt(-2 * std::log(1 - p));
    x = -(((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1);
  } else {
    const double q = p - 0.5, r = q * q;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1);
  }
  const double e = 0.5 * std::erfc(-x / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2 * kPi) * std::exp(x * x / 2);
  return x - u / (1 + x * u / 2);
}

}  // namespace urbantoll::gnss
