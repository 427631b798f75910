// Receiver clock truth: bias and drift as a two-state random walk driven by the oscillator's
// Allan-variance coefficients h0 (white frequency) and h-2 (random-walk frequency).
#pragma once

#include "sim/signal/random.hpp"

namespace urbantoll::sim {

struct ReceiverClockOptions {
  double initial_bias_max_s = 1e-4;       // initial bias uniform in [-max, max]
  double initial_drift_sigma_sps = 5e-8;  // initial drift ~ N(0, sigma): a TCXO's 0.05 ppm
  double h0 = 2e-19;                      // TCXO (Brown & Hwang, table 9.1: 2e-19, 7e-21, 2e-20)
  double h_minus2 = 2e-20;
};

/// Clock state; advance() applies the exact discrete process noise of the two-state model
///   Q = [[q1 dt + q2 dt^3/3, q2 dt^2/2], [q2 dt^2/2, q2 dt]],  q1 = h0/2, q2 = 2 pi^2 h-2.
class ReceiverClock {
 public:
  ReceiverClock(const ReceiverClockOptions& options, Random& rng);
  void advance(double dt_s, Random& rng);
  double bias_s() const { return bias_s_; }
  double drift_sps() const { return drift_sps_; }

 private:
  ReceiverClockOptions options_;
  double bias_s_ = 0.0;
  double drift_sps_ = 0.0;
};

}  // namespace urbantoll::sim
