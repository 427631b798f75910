// Truth ionosphere, deliberately not the solver's Klobuchar: its vertical delay x a slowly varying
// scale + a travelling wave, on a 450 km shell with the single-layer mapping (Klobuchar: 350 km, F).
#pragma once

#include "gnss/ephemeris/broadcast_records.hpp"
#include "gnss/frames/frames.hpp"
#include "sim/signal/random.hpp"

namespace urbantoll::sim {

struct TruthIonosphereOptions {
  double shell_height_m = 450e3;
  double scale_min = 0.6, scale_max = 1.4;  // mean of the factor on Klobuchar, uniform per run
  double scale_amplitude = 0.15;            // its sinusoidal variation ...
  double scale_period_s = 7200.0;           // ... over this period
  double wave_amplitude_m = 0.3;            // travelling-ionospheric-disturbance vertical L1 delay
  double wave_length_m = 250e3;
  double wave_period_s = 1800.0;
};

/// GPS Klobuchar coefficients for when a navigation file gives none (values of brdc1820.10n,
/// 2010-07-01), so that the truth always has an ionosphere.
gnss::KlobucharCoefficients default_klobuchar();

class TruthIonosphere {
 public:
  /// Draws the run's scale mean, phases and wave direction from rng.
  TruthIonosphere(const gnss::KlobucharCoefficients& gps_klobuchar, const TruthIonosphereOptions& options,
                  Random& rng);

  /// Vertical L1 delay [m] at the shell pierce point of the ray from rx at azel, GPS time of week.
  double vertical_l1_m(double gps_tow_s, const gnss::Geodetic& rx, const gnss::AzEl& azel) const;
  /// Single-layer mapping factor at elevation el for this shell height.
  double mapping(double elevation_rad) const;
  /// Slant delay [m] on a carrier of freq_hz: vertical_l1 * mapping * (f_L1 / f)^2.
  double slant_m(double vertical_l1_m, double elevation_rad, double freq_hz) const;

  double scale_mean() const { return scale_mean_; }
  const TruthIonosphereOptions& options() const { return options_; }

 private:
  gnss::KlobucharCoefficients klobuchar_;
  TruthIonosphereOptions options_;
  double scale_mean_ = 1.0;
  double scale_phase_rad_ = 0.0;
  double wave_phase_rad_ = 0.0;
  double wave_dir_rad_ = 0.0;
};

}  // namespace urbantoll::sim
