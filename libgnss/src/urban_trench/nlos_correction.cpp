#include "gnss/urban_trench/nlos_correction.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <stdexcept>

namespace urbantoll::gnss {

const char* to_string(NlosPolicy p) {
  switch (p) {
    case NlosPolicy::Keep:
      return "keep";
    case NlosPolicy::Exclude:
      return "exclude";
    case NlosPolicy::Correct:
      return "correct";
  }
  return "?";
}

NlosPolicy nlos_policy_from_string(const std::string& s) {
  if (s == "keep") return NlosPolicy::Keep;
  if (s == "exclude") return NlosPolicy::Exclude;
  if (s == "correct") return NlosPolicy::Correct;
  throw std::invalid_argument("unknown NLOS policy '" + s + "' (keep, exclude or correct)");
}

const char* to_string(MixedFill f) { return f == MixedFill::All ? "all" : "until-solvable"; }

MixedFill mixed_fill_from_string(const std::string& s) {
  if (s == "all") return MixedFill::All;
  if (s == "until-solvable") return MixedFill::UntilSolvable;
  throw std::invalid_argument("unknown mixed fill '" + s + "' (all or until-solvable)");
}

std::string NlosCorrectionOptions::validate() const {
  if (max_reflections < 0 || max_reflections > kMaxTrenchReflections)
    return "trench max_reflections must be 0..3";
  if (!(correction_sigma_m > 0.0) || !std::isfinite(correction_sigma_m))
    return "trench correction_sigma_m must be > 0";
  if (!(correction_sigma_fraction >= 0.0) || correction_sigma_fraction > 1.0)
    return "trench correction_sigma_fraction must be in [0, 1]";
  if (!(class_margin_sigmas >= 0.0) || !std::isfinite(class_margin_sigmas))
    return "trench class_margin_sigmas must be >= 0";
  if (!(cn0_los_margin_db >= 0.0) || !std::isfinite(cn0_los_margin_db))
    return "trench cn0_los_margin_db must be >= 0";
  if (!std::isfinite(cn0_elevation_slope_db)) return "trench cn0_elevation_slope_db must be finite";
  if (!(corrected_sigma_at_ref_m > 0.0) || !std::isfinite(corrected_sigma_at_ref_m))
    return "trench corrected_sigma_at_ref_m must be > 0";
  return {};
}

void classify_satellites(const StreetSection& section, double lateral_p, TrenchSats& sats) {
  for (TrenchSat& s : sats) {
    s.prediction = predict_signal(section, lateral_p, s.azimuth_rad, s.elevation_rad);
    s.sin_beta = std::sin(s.azimuth_rad - section.azimuth_rad);
    s.cos_el = std::cos(s.elevation_rad);
  }
}

namespace {

/// The pieces of one satellite's geometry across the street the corrections depend on.
struct CrossGeometry {
  double abs_sin_beta, cross_cos;  // |sin(beta)|, cos(el)|sin(beta)|
  double near_m, far_m, h_near_m;
};

CrossGeometry cross_geometry(const StreetSection& s, double p, const TrenchSat& sat) {
  const double sb = sat.sin_beta;
  const bool left = sb < 0.0;
  const double near = (left ? p : 1.0 - p) * s.width_m;
  return {std::abs(sb), sat.cos_el * std::abs(sb), near, s.width_m - near,
          left ? s.height_left_m : s.height_right_m};
}

/// Variance of a k-reflection correction from the section's W and P uncertainty: the image offset
/// is 2 floor(k/2) W (+ 2 far for odd k), far = (1 - P) W or P W.
double correction_geometry_variance_m2(const StreetSection& s, const CrossGeometry& g, int k) {
  const bool odd = (k % 2) == 1;
  const double d_dw = 2.0 * (k / 2) + (odd ? 2.0 * g.far_m / s.width_m : 0.0);
  const double d_dp = odd ? 2.0 * s.width_m : 0.0;
  const double vw = d_dw * s.width_sigma_m * g.cross_cos, vp = d_dp * s.lateral_sigma_p * g.cross_cos;
  return vw * vw + vp * vp;
}

/// One-sigma uncertainty of the critical elevation el_1 = atan(H |sin b| / near) from the section's
/// height, width and lateral uncertainty.
double critical_elevation_sigma_rad(const StreetSection& s, const CrossGeometry& g) {
  if (g.near_m <= 0.0 || g.h_near_m <= 0.0) return 0.0;
  const double x = g.h_near_m * g.abs_sin_beta / g.near_m;
  const double k = 1.0 / (1.0 + x * x);
  const double d_dh = k * g.abs_sin_beta / g.near_m;
  const double d_dnear = -k * x / g.near_m;
  const double near_frac = g.near_m / s.width_m;
  const double a = d_dh * s.height_sigma_m, b = d_dnear * near_frac * s.width_sigma_m,
               c = d_dnear * s.width_m * s.lateral_sigma_p;
  return std::sqrt(a * a + b * b + c * c);
}

double normal_tail(double z) { return 0.5 * std::erfc(z / std::sqrt(2.0)); }

/// The chance the prediction is on the wrong side of the wall top, and the range error then.
void add_class_uncertainty(const NlosCorrectionOptions& o, const StreetSection& s, double p, TrenchSat& sat) {
  const CrossGeometry g = cross_geometry(s, p, sat);
  const double el_c = sat.prediction.critical_elevation_rad;
  const double sigma = critical_elevation_sigma_rad(s, g);
  if (el_c <= 0.0 || sigma <= 0.0) return;
  const double margin = std::abs(sat.elevation_rad - el_c) / sigma;
  if (margin > o.class_margin_sigmas) return;
  const double flip = normal_tail(margin);
  double error_m = 0.0;
  if (sat.prediction.signal_class == SignalClass::Los) {
    // Just under the wall top, the range would carry the NLOS path's extra length.
    const SignalPrediction below = predict_signal(s, p, sat.azimuth_rad, el_c * (1.0 - 1e-9));
    error_m = below.signal_class == SignalClass::Nlos ? below.extra_m : 0.0;
  } else {
    error_m = sat.correction_m;  // in fact LOS: the whole correction is wrong
  }
  sat.added_variance_m2 += flip * error_m * error_m;
  sat.bias_bound_m = std::max(sat.bias_bound_m, error_m);
}

/// A predicted NLOS / blocked signal as strong as a direct one at its elevation.
bool strong_as_los(const NlosCorrectionOptions& o, const SignalLevels& lv, double cn0_dbhz, double el_rad) {
  if (o.cn0_los_margin_db <= 0.0 || !lv.los_law_known || cn0_dbhz <= 0.0) return false;
  const double los_dbhz = lv.los_offset_dbhz + o.cn0_elevation_slope_db * std::sin(el_rad);
  return cn0_dbhz >= los_dbhz - o.cn0_los_margin_db;
}

void correct_one(const NlosCorrectionOptions& o, const StreetSection& s, double p, TrenchSat& sat) {
  const CrossGeometry g = cross_geometry(s, p, sat);
  const int k = sat.prediction.reflections;
  sat.correction_m = sat.prediction.extra_m;
  const double rel = o.correction_sigma_fraction * sat.correction_m;
  const double var =
      o.correction_sigma_m * o.correction_sigma_m + rel * rel + correction_geometry_variance_m2(s, g, k);
  sat.added_variance_m2 = var;
  // The bound a corrected range may still carry: 3 sigma of the correction model (99.7 %).
  sat.bias_bound_m = 3.0 * std::sqrt(var);
}

/// Correct's order (§4.1): fewer reflections first, then higher elevation.
bool brought_in_before(const TrenchSat& a, const TrenchSat& b) {
  if (a.prediction.reflections != b.prediction.reflections)
    return a.prediction.reflections < b.prediction.reflections;
  return a.elevation_rad > b.elevation_rad;
}

}  // namespace

void apply_nlos_policy(const NlosCorrectionOptions& o, const StreetSection& section, double lateral_p,
                       const SignalLevels& levels, const MeasurementSet& in, TrenchSats& sats,
                       MeasurementSet& out) {
  out.clear();
  const int n = static_cast<int>(in.size());
  std::array<int, kMaxSatsPerEpoch> order{};
  int candidates = 0;
  for (int i = 0; i < n; ++i) {
    TrenchSat& s = sats[i];
    s.dropped = s.as_measured = false;
    s.correction_m = s.added_variance_m2 = s.bias_bound_m = 0.0;
    const SignalClass c = s.prediction.signal_class;
    s.disputed = c != SignalClass::Los && strong_as_los(o, levels, in[i].cn0_dbhz, s.elevation_rad);
    if (o.policy == NlosPolicy::Keep || c == SignalClass::Los || s.disputed) continue;
    s.dropped = true;  // until Correct brings it in
    if (o.policy == NlosPolicy::Correct && c == SignalClass::Nlos &&
        s.prediction.reflections <= o.max_reflections)
      order[candidates++] = i;
  }
  if (o.policy != NlosPolicy::Keep)
    for (int i = 0; i < n; ++i)
      if (!sats[i].dropped) add_class_uncertainty(o, section, lateral_p, sats[i]);
  std::sort(order.begin(), order.begin() + candidates,
            [&](int a, int b) { return brought_in_before(sats[a], sats[b]); });
  std::uint32_t groups = 0;
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (!sats[i].dropped) {
      groups |= 1u << clock_group(in[i].sat.system);
      ++count;
    }
  for (int j = 0; j < candidates; ++j) {
    const int i = order[j];
    if (o.fill == MixedFill::UntilSolvable && count >= 3 + std::popcount(groups)) break;
    TrenchSat& s = sats[i];
    s.dropped = false;
    correct_one(o, section, lateral_p, s);
    add_class_uncertainty(o, section, lateral_p, s);
    groups |= 1u << clock_group(in[i].sat.system);
    ++count;
  }
  if (o.policy == NlosPolicy::Correct && o.fill == MixedFill::All && o.keep_uncorrectable)
    for (TrenchSat& s : sats)
      if (s.dropped) {
        s.dropped = false;
        s.as_measured = true;
      }
  for (int i = 0; i < n; ++i) {
    if (sats[i].dropped) continue;
    Measurement m = in[i];
    m.range_m -= sats[i].correction_m;
    m.prior_variance_m2 += sats[i].added_variance_m2;
    const bool corrected = sats[i].correction_m != 0.0;
    const bool decided_los = o.trench_weights && o.policy != NlosPolicy::Keep && !sats[i].disputed &&
                             sats[i].prediction.signal_class == SignalClass::Los;
    if ((corrected || decided_los) && m.cn0_dbhz > 0.0)
      m.sigma_override_m =
          o.corrected_sigma_at_ref_m * std::pow(10.0, (levels.cn0_ref_dbhz - m.cn0_dbhz) / 20.0);
    out.push_back(m);
  }
}

}  // namespace urbantoll::gnss
