// Street sections learned from the fleet: the Urban Trench's W, H_left, H_right (and P) of each
// section estimated from many vehicles' per-satellite C/N0 and residuals, by maximising their
// likelihood under the trench model (gnss::predict_signal). docs/urban-trench.md, "Learned from
// the fleet"; the method is described in section_learn.cpp.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "tolling/trench/section_index.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::trench {

/// Which sections of the set are learned (the others are written back unchanged).
enum class LearnSelection : std::uint8_t {
  All,      // every section with enough data
  Guessed,  // only those whose heights rest on a default (height_guessed) or that have no wall at all
};
const char* to_string(LearnSelection s);
LearnSelection learn_selection_from_string(const std::string& s);  // all|guessed; throws otherwise

/// Every default carries its reason in section_learn.cpp (next to the method).
struct LearnOptions {
  LearnSelection selection = LearnSelection::All;
  // The coarse grid (W x H_left x H_right at three P), then a compass search down to the fine
  // steps. Heights are above the antenna, as in the sections file.
  double width_min_m = 6.0, width_max_m = 60.0, width_step_m = 3.0;
  double height_min_m = 0.0, height_max_m = 45.0, height_step_m = 3.0;
  double width_fine_m = 0.25, height_fine_m = 0.25;
  bool per_side_heights = true;  // false: one H for both sides
  bool learn_lateral = true;     // also P (of from -> to travel; mirrored for the other direction)
  double lateral_fine = 0.01;    // P's finest step (fraction of W)
  // Enough data.
  int min_passes = 3;
  int min_observations = 100;
  double epoch_spacing_s = 2.0;        // within a pass, epochs used at least this far apart
  int max_coarse_observations = 1500;  // the coarse grid sees an even subsample of at most this
  // The evidence model.
  double los_quantile = 0.9;              // C/N0 LOS law: this quantile of C/N0 per sin(el) bin
  int law_bins = 10;                      // sin(el) bins of the law
  int law_min_per_bin = 20;               // observations a bin needs to count
  double law_drop_db = 2.0;               // a bin this far below the line is NLOS-dominated: dropped
  double nlos_deficit_db = 5.0;           // C/N0 this far below the law "looks NLOS"
  double p_looks_nlos_if_los = 0.1;       // the C/N0 look: a direct signal that looks NLOS ...
  double p_looks_los_if_nlos = 0.1;       // ... and a reflected one that looks LOS
  double p_trench_los_if_nlos = 0.2;      // the trench's errors: predicted NLOS or blocked, direct ...
  double p_trench_nlos_if_los = 0.05;     // ... and predicted LOS, reflected
  double p_same_reflections = 0.8;        // a reflected signal's path has the trench's count of bounces
  double p_blocked_tracked = 1.0;         // a tracked signal the trench calls blocked (vs NLOS)
  bool use_residuals = true;              // the residual term
  double residual_sigma_40_m = 1.0;       // code noise at 40 dB-Hz, growing as 1/sqrt(C/N0)
  double residual_floor_m = 2.0;          // model error of every residual (atmosphere, facades)
  double residual_extra_fraction = 0.15;  // and a share of the predicted extra path
  double residual_outlier_probability = 0.05;
  double residual_outlier_range_m = 300.0;
  // The prior toward the section's given numbers (0 = none): a Gaussian with these sigmas (or the
  // section's own W_sigma / H_sigma / P_sigma when larger), its log-density times prior_weight.
  double prior_weight = 1.0;
  double prior_width_sigma_m = 10.0, prior_height_sigma_m = 10.0, prior_lateral_sigma = 0.25;
  // The spread (W_sigma, H_sigma, P_sigma): delete-a-group jackknife over the passes.
  int jackknife_groups = 8;
  int threads = 0;  // sections fitted in parallel; 0 = the hardware's
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// One tracked signal of one vehicle epoch in one section, as `urbantoll solve --residuals` gives it.
/// Its lateral position is the section's P (learned or given) for a from -> to pass, 1 - P for a
/// reversed one, as the trench stage places a vehicle.
struct SatObservation {
  double azimuth_rad = 0.0, elevation_rad = 0.0;
  double cn0_dbhz = 0.0;
  double residual_m = 0.0;  // observed - modelled at the solver's least-squares solution (NaN: none)
  bool used = false;        // in the solution (only used signals can be strong ones)
  int clock = 0;            // receiver clock group (the constellation) of the solution
  std::int64_t epoch = 0;   // the observations of one vehicle epoch share it
  double time_s = 0.0;      // epoch time (for the spacing within a pass)
  int pass = 0;             // the vehicle pass: its consecutive epochs in this section
  bool reversed = false;    // the pass drives the section to -> from (P mirrored)
};

/// The direct-signal C/N0 law, cn0 = horizon + (zenith - horizon) sin(el), and how it was found.
struct Cn0Law {
  double horizon_dbhz = 32.0, zenith_dbhz = 47.0;
  std::int64_t observations = 0;
  int bins = 0;  // bins that counted (0: the law was given, not fitted)
  double at(double elevation_rad) const;
};

/// The upper `los_quantile` of C/N0 per sin(el) bin (bins of at least law_min_per_bin), a straight
/// line through them (each bin counting once, slope >= 0: a patch antenna gains towards the zenith),
/// refitted without the bins more than law_drop_db under it. With fewer than two bins: flat at the
/// quantile of all. Throws std::invalid_argument when obs is empty or has no C/N0.
Cn0Law fit_los_cn0_law(std::span<const SatObservation> obs, const LearnOptions& options = {});

enum class LearnOutcome : std::uint8_t { Learned, NotSelected, FewPasses, FewObservations };
const char* to_string(LearnOutcome o);

/// One section's fit.
struct SectionFit {
  std::uint32_t section = 0;
  LearnOutcome outcome = LearnOutcome::NotSelected;
  int passes = 0;
  std::int64_t observations = 0;  // after the epoch spacing
  std::int64_t epochs = 0;
  double width_m = 0.0, height_left_m = 0.0, height_right_m = 0.0, lateral_p = 0.5;
  double width_sigma_m = 0.0, height_sigma_m = 0.0, lateral_sigma_p = 0.0;
  // Fit quality.
  double log_likelihood_per_obs = 0.0;  // at the estimate (prior excluded)
  double gain_per_obs = 0.0;            // ... minus at the section's given numbers
  double agreement = 0.0;               // C/N0 evidence agreeing with the predicted class
  double nlos_predicted = 0.0;          // share of observations predicted NLOS or blocked
  double looks_nlos_if_los = 0.0;       // the confusion at the estimate: among predicted LOS ...
  double looks_los_if_nlos = 0.0;       // ... and among predicted NLOS or blocked
  std::int64_t residuals = 0;           // signals whose residual counted (a weak one in an epoch
                                        // with enough strong signals to re-solve it)
  double residual_median_m = 0.0;       // their median |observed - predicted| (mean path)
};

struct LearnSummary {
  std::int64_t sections = 0;
  std::int64_t learned = 0;
  std::int64_t not_selected = 0;
  std::int64_t skipped_few_passes = 0;
  std::int64_t skipped_few_observations = 0;
  std::int64_t observations = 0;       // given, in any section
  std::int64_t observations_used = 0;  // in learned sections, after the epoch spacing
  std::int64_t passes_used = 0;
  Cn0Law law;
  // The confusion the fits imply (learned sections): looks NLOS among predicted LOS, looks LOS
  // among predicted NLOS. Far from the options' values means the evidence model does not suit.
  double looks_nlos_if_los = 0.0, looks_los_if_nlos = 0.0;
  std::vector<SectionFit> fits;  // one per section of the set, in its order
  std::string to_string() const;
};

/// Fits one section from its observations (all of one section) with the given law.
/// Throws std::invalid_argument with validate()'s message for invalid options.
SectionFit fit_section(const SectionRecord& record, std::span<const SatObservation> obs, const Cn0Law& law,
                       const LearnOptions& options = {});

/// Learns the sections of `set` (in place: W, H_left, H_right, P, their sigmas, origin Learned,
/// passes, height_guessed false) from `by_section[i]` = the observations in section i (size =
/// set.sections.size()). `law`: null = fitted from every observation given (and `extra_law_obs`,
/// observations outside any section, e.g. open sky). Throws std::invalid_argument for invalid
/// options or a size mismatch.
LearnSummary learn_sections(SectionSet& set, const std::vector<std::vector<SatObservation>>& by_section,
                            const LearnOptions& options = {}, const Cn0Law* law = nullptr,
                            std::span<const SatObservation> extra_law_obs = {});

/// One epoch of a vehicle, for pass building.
struct VehicleEpoch {
  std::int64_t epoch = 0;  // the id its observations carry
  double time_s = 0.0;
  Eigen::Vector3d ecef_m{0, 0, 0};  // the fix
};

/// Where an epoch was: its section (-1: none or a dropped run) and pass.
struct EpochPlace {
  std::int64_t epoch = 0;
  int section = -1;
  int pass = -1;
  bool reversed = false;
};

struct PassOptions {
  /// A run of fewer consecutive epochs in one section is dropped and the runs on either side of it,
  /// when in the same section, are one pass: a fix that strays across a facade for an epoch or two
  /// does not cut a pass nor make one.
  int min_pass_epochs = 3;
  /// A longer time between two fixes of the vehicle ends a pass (a tunnel, a parked car).
  double max_gap_s = 30.0;
  std::string validate() const;
};

/// A vehicle's epochs (in time order) -> sections and passes. Pass ids start at `next_pass` and it
/// is advanced. A pass's direction is the sign of the slope of along_m over time (least squares).
std::vector<EpochPlace> assign_passes(const SectionIndex& index, std::span<const VehicleEpoch> epochs,
                                      int& next_pass, const PassOptions& options = {});

}  // namespace urbantoll::trench
