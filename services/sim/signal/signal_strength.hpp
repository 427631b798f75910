// C/N0 of a received signal: an elevation law for the direct signal, a loss per reflection for
// reflected ones, the interference of delayed copies within a chip, and a tracking threshold.
#pragma once

namespace urbantoll::sim {

struct SignalStrengthOptions {
  double cn0_zenith_dbhz = 47.0;          // direct signal at 90 deg (patch antenna on a car roof)
  double cn0_horizon_dbhz = 32.0;         // direct signal at 0 deg; linear in sin(el) in between
  double reflection_loss_db = 7.0;        // per bounce on a facade (concrete/glass)
  double polarization_loss_db = 0.0;      // extra after an odd number of bounces (LHCP into an RHCP antenna)
  double fading_sigma_db = 1.0;           // white C/N0 fluctuation per epoch
  double tracking_threshold_dbhz = 20.0;  // below it the signal is not tracked
};

/// C/N0 of the direct signal at elevation el (clamped to [0, 90] deg).
double direct_cn0_dbhz(const SignalStrengthOptions& o, double elevation_rad);
/// Amplitude of a path reflected n times relative to the direct one:
/// 10^(-(loss n + polarization loss if n is odd) / 20).
double reflection_amplitude(const SignalStrengthOptions& o, int reflections);

}  // namespace urbantoll::sim
