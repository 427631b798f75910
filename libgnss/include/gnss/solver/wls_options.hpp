// Options of the pseudorange model and of the single-epoch least-squares solver: atmosphere
// models, weighting law, elevation mask and Gauss-Newton stopping rules.
#pragma once

#include <string>

#include "gnss/atmosphere/troposphere.hpp"
#include "gnss/core/constants.hpp"
#include "gnss/ephemeris/broadcast_records.hpp"

namespace urbantoll::gnss {

enum class WeightModel {
  Uniform,    // sigma = sigma0
  Elevation,  // sigma^2 = sigma0^2 (1 + 1/sin(el)) / 2   (RTKLIB's single-mode law at the default sigma0)
  Cn0,        // sigma^2 = sigma0^2 / sin^2(el) + (sigma_cn0 * 10^((cn0_ref - cn0) / cn0_decade))^2
  Rtklib,     // RTKLIB 2.4.3 single mode: elevation law + quantised URA + code bias + model
              // variances (5 m iono / 3 m tropo when the model is off), for like-for-like comparison
};

enum class IonoModel { None, Klobuchar };

struct WlsOptions {
  double elevation_mask_rad = 10.0 * kPi / 180.0;  // RTKLIB's usual mask; urban NLOS is mostly low
  IonoModel iono = IonoModel::Klobuchar;
  bool troposphere = true;
  TropoMapping tropo_mapping = TropoMapping::Niell;
  WeightModel weighting = WeightModel::Cn0;
  double sigma0_m = 0.3 * 1.41421356237;  // RTKLIB: err0*err1 = 100 * 0.003 m per term (two terms)
  // C/N0 model: sigma at cn0_ref, growing tenfold for every cn0_decade_db below it. 3 m and 8 dB
  // fit the Hong Kong drive's truth residuals (docs/accuracy.md, "What makes the difference").
  double sigma_cn0_m = 3.0;
  double cn0_ref_dbhz = 40.0;  // start value; the pipeline adapts it to the receiver (Cn0Reference)
  double cn0_decade_db = 8.0;
  bool model_variances = true;     // add ionosphere/troposphere model and broadcast-orbit variances
  double code_bias_sigma_m = 0.3;  // RTKLIB's ERR_CBIAS
  int max_iterations = 10;         // RTKLIB's MAXITR: a warm start converges in 2-3
  double convergence_m = 1e-4;     // position step below which Gauss-Newton stops (0.1 mm)
  /// Elevations, ionosphere, mapping factors and weights are refreshed while the position still
  /// moves more than this per iteration, so the converged solution uses models evaluated within
  /// this distance of it (larger values save an evaluation per epoch but let the elevation mask
  /// decide on stale elevations: 100 m moved one Hong Kong fix by 5 m against RTKLIB). The
  /// troposphere's height dependence is re-evaluated at every iteration.
  double refresh_threshold_m = 1.0;
  KlobucharCoefficients gps_klobuchar;  // invalid: taken from the navigation data of each call
  KlobucharCoefficients beidou_klobuchar;

  /// Empty when the options are usable; otherwise a readable message naming the bad option.
  std::string validate() const;
};

}  // namespace urbantoll::gnss
