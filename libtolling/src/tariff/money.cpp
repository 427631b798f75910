// Rounding of distance x rate to integer minor units (half-up, in long double so that a product
// ending exactly in .5 minor units, e.g. 2 m at 250 per km, is not lost to binary rounding).
#include "tolling/tariff/money.hpp"

#include <cmath>
#include <stdexcept>

namespace urbantoll::tariff {

std::int64_t amount_minor(double distance_m, std::int64_t minor_per_km) {
  if (!std::isfinite(distance_m) || distance_m < 0.0)
    throw std::invalid_argument("amount_minor: bad distance");
  if (minor_per_km < 0) throw std::invalid_argument("amount_minor: negative rate");
  const long double exact =
      static_cast<long double>(distance_m) * static_cast<long double>(minor_per_km) / 1000.0L;
  return static_cast<std::int64_t>(std::floor(exact + 0.5L));
}

}  // namespace urbantoll::tariff
