#include "gnss/urban_trench/trench_stage.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "gnss/frames/frames.hpp"
#include "gnss/solver/measurement_model.hpp"
#include "gnss/solver/wls.hpp"

namespace urbantoll::gnss {

const char* to_string(TrenchState s) {
  switch (s) {
    case TrenchState::Off:
      return "off";
    case TrenchState::NoPrior:
      return "no-prior";
    case TrenchState::NoSection:
      return "no-section";
    case TrenchState::Applied:
      return "applied";
  }
  return "?";
}

std::string TrenchOptions::validate() const {
  if (const std::string e = correction.validate(); !e.empty()) return e;
  if (lateral_hypotheses < 1 || lateral_hypotheses > 16) return "trench lateral_hypotheses must be 1..16";
  if (!(max_prior_age_s > 0.0)) return "trench max_prior_age_s must be > 0";
  if (!(min_heading_speed_mps >= 0.0)) return "trench min_heading_speed_mps must be >= 0";
  return {};
}

TrenchStage::TrenchStage(TrenchOptions options) : options_(options) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
}

namespace {

/// The vehicle's P in the section's from -> to frame: a vehicle driving to -> from keeps to its
/// own right, which is the mirror image across the carriageway.
double lateral_for_heading(const StreetSection& s, const Eigen::Vector2d* heading_en, bool* reversed) {
  *reversed = false;
  if (heading_en) {
    const Eigen::Vector2d along(std::sin(s.azimuth_rad), std::cos(s.azimuth_rad));
    *reversed = heading_en->dot(along) < 0.0;
  }
  return *reversed ? s.lateral_min_p + s.lateral_max_p - s.lateral_p : s.lateral_p;
}

void count(const TrenchSats& sats, TrenchSummary& out) {
  for (const TrenchSat& t : sats) {
    out.los += t.prediction.signal_class == SignalClass::Los;
    out.nlos += t.prediction.signal_class == SignalClass::Nlos;
    out.blocked += t.prediction.signal_class == SignalClass::Blocked;
    out.dropped += t.dropped;
    out.disputed += t.disputed;
    out.corrected += !t.dropped && t.correction_m != 0.0;
    if (!t.dropped) out.correction_m += t.correction_m;
  }
}

}  // namespace

double TrenchStage::trial_cost(const MeasurementSet& set, const WlsOptions& wls, double tow, double doy,
                               const Eigen::Vector3d& prior) const {
  const WlsSolution sol = solve_wls(set, wls, tow, doy, prior);
  const int dof = sol.used - sol.unknowns;
  // No redundancy, no evidence: such a hypothesis loses to any that can be checked.
  if (!sol.valid || dof < 1) return std::numeric_limits<double>::max() / 2 - (sol.valid ? sol.used : 0);
  return sol.weighted_sse / dof;
}

/// The LOS C/N0 law's offset from this epoch's LOS predictions (median of C/N0 - slope sin el),
/// smoothed over epochs: a receiver's and antenna's level differs by several dB, and changes slowly.
void TrenchStage::update_los_law(const MeasurementSet& in) {
  std::array<double, kMaxSatsPerEpoch> v{};
  int n = 0;
  for (std::size_t i = 0; i < in.size(); ++i)
    if (sats_[i].prediction.signal_class == SignalClass::Los && !sats_[i].disputed && in[i].cn0_dbhz > 0.0)
      v[n++] = in[i].cn0_dbhz - options_.correction.cn0_elevation_slope_db * std::sin(sats_[i].elevation_rad);
  if (n < 2) return;  // one signal is no level
  std::nth_element(v.begin(), v.begin() + n / 2, v.begin() + n);
  const double median = v[n / 2];
  // 0.2: a time constant of ~5 epochs, quick at start, steady against one epoch's multipath.
  levels_.los_offset_dbhz = levels_.los_law_known ? 0.8 * levels_.los_offset_dbhz + 0.2 * median : median;
  levels_.los_law_known = true;
}

TrenchSummary TrenchStage::apply(const MeasurementSet& in, const Eigen::Vector3d& prior_m,
                                 const Eigen::Vector2d* heading_en, const StreetSectionSource& sections,
                                 const WlsOptions& wls, double gps_tow_s, double day_of_year,
                                 MeasurementSet& out) {
  const SectionMatch match = sections.section_at(prior_m);
  if (!match.section) {
    sats_.clear();
    TrenchSummary summary;
    summary.state = TrenchState::NoSection;  // the caller keeps its own set (out is untouched)
    return summary;
  }
  return apply_in(match, in, prior_m, heading_en, wls, gps_tow_s, day_of_year, out, true);
}

TrenchSummary TrenchStage::apply_in(const SectionMatch& match, const MeasurementSet& in,
                                    const Eigen::Vector3d& prior_m, const Eigen::Vector2d* heading_en,
                                    const WlsOptions& wls, double gps_tow_s, double day_of_year,
                                    MeasurementSet& out, bool learn_levels) {
  TrenchSummary summary;
  sats_.clear();
  const StreetSection& sec = *match.section;
  levels_.cn0_ref_dbhz = wls.cn0_ref_dbhz;
  // Step 1: every satellite's azimuth and elevation at the prior.
  const Geodetic g = ecef_to_geodetic(prior_m);
  const Eigen::Matrix3d to_enu = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);  // once per epoch
  for (const Measurement& m : in) {
    TrenchSat t;
    const AzEl ae = azimuth_elevation(to_enu, (m.sat_position_m - prior_m).normalized());
    t.azimuth_rad = ae.azimuth_rad;
    t.elevation_rad = ae.elevation_rad;
    sats_.push_back(t);
  }
  // Step 2: the lateral position, from the direction of travel or from the hypotheses.
  double p = lateral_for_heading(sec, heading_en, &summary.reversed);
  const int n = options_.lateral_hypotheses;
  if (n > 1) {
    double best = std::numeric_limits<double>::max();
    for (int j = 0; j < n; ++j) {
      const double pj = sec.lateral_min_p + (j + 0.5) / n * (sec.lateral_max_p - sec.lateral_min_p);
      trial_sats_ = sats_;
      classify_satellites(sec, pj, trial_sats_);
      apply_nlos_policy(options_.correction, sec, pj, levels_, in, trial_sats_, trial_);
      const double cost = trial_cost(trial_, wls, gps_tow_s, day_of_year, prior_m);
      if (cost < best) {
        best = cost;
        p = pj;
      }
    }
    summary.hypotheses = n;
  }
  // Step 3: classify at P and apply the policy.
  classify_satellites(sec, p, sats_);
  apply_nlos_policy(options_.correction, sec, p, levels_, in, sats_, out);
  if (learn_levels) update_los_law(in);
  summary.state = TrenchState::Applied;
  summary.section = sec.index;
  summary.lateral_p = p;
  summary.width_m = sec.width_m;
  count(sats_, summary);
  return summary;
}

}  // namespace urbantoll::gnss
