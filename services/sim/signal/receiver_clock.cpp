#include "sim/signal/receiver_clock.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::sim {

ReceiverClock::ReceiverClock(const ReceiverClockOptions& options, Random& rng) : options_(options) {
  bias_s_ = rng.uniform(-options.initial_bias_max_s, options.initial_bias_max_s);
  drift_sps_ = rng.normal(0.0, options.initial_drift_sigma_sps);
}

void ReceiverClock::advance(double dt_s, Random& rng) {
  if (!(dt_s > 0.0)) return;
  const double q1 = options_.h0 / 2.0;
  const double q2 = 2.0 * 3.14159265358979323846 * 3.14159265358979323846 * options_.h_minus2;
  const double qbb = q1 * dt_s + q2 * dt_s * dt_s * dt_s / 3.0;
  const double qbd = q2 * dt_s * dt_s / 2.0;
  const double qdd = q2 * dt_s;
  // Cholesky of Q: [[l11, 0], [l21, l22]].
  const double l11 = std::sqrt(qbb);
  const double l21 = l11 > 0.0 ? qbd / l11 : 0.0;
  const double l22 = std::sqrt(std::max(0.0, qdd - l21 * l21));
  const double w1 = rng.normal();
  const double w2 = rng.normal();
  bias_s_ += drift_sps_ * dt_s + l11 * w1;
  drift_sps_ += l21 * w1 + l22 * w2;
}

}  // namespace urbantoll::sim
