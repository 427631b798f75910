// Truth troposphere of the simulator, deliberately not the solver's Saastamoinen + Niell:
// Hopfield's two-quartic model on perturbed surface meteorology, with Hopfield's own mapping.
#pragma once

#include "gnss/frames/frames.hpp"
#include "sim/signal/random.hpp"

namespace urbantoll::sim {

struct TruthTroposphereOptions {
  double pressure_sigma_hpa = 5.0;                 // surface pressure = standard atmosphere + N(0, sigma)
  double temperature_sigma_k = 5.0;                // surface temperature = standard + N(0, sigma)
  double humidity_min = 0.4, humidity_max = 0.95;  // relative humidity, uniform per run
};

struct SurfaceMeteo {
  double pressure_hpa = 1013.25;
  double temperature_k = 288.15;
  double relative_humidity = 0.5;
};

class TruthTroposphere {
 public:
  /// Draws the run's surface meteorology at site from rng.
  TruthTroposphere(const gnss::Geodetic& site, const TruthTroposphereOptions& options, Random& rng);
  /// Given meteorology (tests).
  TruthTroposphere(const SurfaceMeteo& meteo);

  /// Slant delay [m] at elevation el (0 below the horizon is clamped to the horizon).
  double slant_m(double elevation_rad) const;
  double zenith_dry_m() const { return zenith_dry_m_; }
  double zenith_wet_m() const { return zenith_wet_m_; }
  const SurfaceMeteo& meteo() const { return meteo_; }

 private:
  void compute_zenith();
  SurfaceMeteo meteo_;
  double zenith_dry_m_ = 0.0;
  double zenith_wet_m_ = 0.0;
};

}  // namespace urbantoll::sim
