// The Urban Trench as a stage of the positioning pipeline: at the prior position, find the street
// section, choose the lateral position P, classify every satellite and hand the estimator the set
// the NLOS policy leaves (the paper's LOS-only or mixed solver, with any estimator behind it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "gnss/solver/measurement.hpp"
#include "gnss/solver/wls_options.hpp"
#include "gnss/urban_trench/nlos_correction.hpp"
#include "gnss/urban_trench/street_section.hpp"

namespace urbantoll::gnss {

struct TrenchOptions {
  NlosCorrectionOptions correction;
  /// 1: the section's P, mirrored (1 - P) when the vehicle drives the segment to -> from;
  /// N >= 2: N lateral positions evenly across the carriageway [P_min, P_max], each classified,
  /// corrected and solved; the most consistent (smallest residual chi-square per degree of
  /// freedom) wins (the paper's "multiple hypotheses on P").
  int lateral_hypotheses = 1;
  /// A previous fix older than this is no prior (an all-satellite solution is made instead):
  /// at 15 m/s a 10 s old fix is 150 m away, several sections off.
  double max_prior_age_s = 10.0;
  /// Below this speed the heading (hence the side of the road) is not trusted.
  double min_heading_speed_mps = 2.0;

  std::string validate() const;  // empty when usable
};

enum class TrenchState : std::uint8_t {
  Off,        // no sections given
  NoPrior,    // no position to look the section up at (first epoch and no all-satellite solution)
  NoSection,  // the prior lies in no section: open sky as far as the map knows
  Applied,
};
const char* to_string(TrenchState s);

/// What the stage did this epoch (Ceres-style summary).
struct TrenchSummary {
  TrenchState state = TrenchState::Off;
  std::uint32_t section = 0;           // index in the source
  double lateral_p = 0.0;              // the P used
  bool reversed = false;               // the vehicle drives the segment to -> from
  int los = 0, nlos = 0, blocked = 0;  // predictions
  int dropped = 0;                     // not given to the estimator
  int disputed = 0;                    // predicted NLOS/blocked but as strong as LOS: kept as LOS
  int corrected = 0;
  double correction_m = 0.0;  // sum of the corrections applied
  int hypotheses = 0;         // lateral hypotheses solved
  double width_m = 0.0;       // the section's W
  // Trench protection level (trench_protection.hpp), 0 when none could be formed.
  double hpl_m = 0.0, vpl_m = 0.0;
};

class TrenchStage {
 public:
  explicit TrenchStage(TrenchOptions options);  // throws std::invalid_argument (validate())

  /// Classifies `in` from `prior_m` (ECEF) in the section `sections` gives there and applies the
  /// policy into `out` (state Applied; otherwise `out` is left as it was and `in` stands). `heading_en` (unit
  /// east/north vector) is the direction of travel, or null. The wls options / time feed the hypotheses'
  /// trial solutions. Allocation-free.
  TrenchSummary apply(const MeasurementSet& in, const Eigen::Vector3d& prior_m,
                      const Eigen::Vector2d* heading_en, const StreetSectionSource& sections,
                      const WlsOptions& wls, double gps_tow_s, double day_of_year, MeasurementSet& out);

  /// The same in a section the caller found (`match.section` not null): the map-aided stage gives
  /// each candidate segment its own. `learn_levels` false leaves the receiver's LOS C/N0 law as it
  /// is (trial applies); learn_levels() updates it from the last apply.
  TrenchSummary apply_in(const SectionMatch& match, const MeasurementSet& in, const Eigen::Vector3d& prior_m,
                         const Eigen::Vector2d* heading_en, const WlsOptions& wls, double gps_tow_s,
                         double day_of_year, MeasurementSet& out, bool learn_levels = true);
  void learn_levels(const MeasurementSet& in) { update_los_law(in); }

  /// Per satellite of the last apply's `in` (same order).
  const TrenchSats& sats() const { return sats_; }
  const TrenchOptions& options() const { return options_; }

 private:
  double trial_cost(const MeasurementSet& set, const WlsOptions& wls, double tow, double doy,
                    const Eigen::Vector3d& prior) const;

  void update_los_law(const MeasurementSet& in);

  TrenchOptions options_;
  SignalLevels levels_;
  TrenchSats sats_;
  TrenchSats trial_sats_;
  MeasurementSet trial_;
};

}  // namespace urbantoll::gnss
