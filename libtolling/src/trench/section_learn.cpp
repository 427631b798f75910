// Street sections learned from the fleet (docs/urban-trench.md, "Learned from the fleet").
//
// The method, per section, from the signals many vehicles tracked while in it:
//
// 1. Evidence. A signal "looks NLOS" when its C/N0 lies more than nlos_deficit_db below the
//    direct-signal law of its elevation. The law is learned from the data themselves (every
//    section and the open sky): the upper los_quantile of C/N0 per sin(el) bin, a straight line in
//    sin(el) through the bins, refitted without the bins that lie more than law_drop_db under it (a
//    reflection only ever loses power: a bin of mostly reflected signals can only pull the line
//    down). Second piece: the residual. The solver's own post-fit residuals have absorbed part of
//    every extra path into the clock and the position, so each epoch is re-solved on its strong
//    (LOS-looking) signals alone; against that solution a weak signal's residual is its extra path
//    plus noise (needs as many strong signals as unknowns, with a PDOP of at most 6).
// 2. The model. A hypothesis theta = (W, H_left, H_right, P) predicts each signal's class with
//    gnss::predict_signal (P for from -> to passes, 1 - P for the others, as the trench stage does).
//    Each signal has a latent true class: the trench's prediction is its prior (wrong with
//    p_trench_los_if_nlos / p_trench_nlos_if_los: gaps, junctions, a fix in the wrong section), the
//    C/N0 look measures it (wrong with p_looks_nlos_if_los / p_looks_los_if_nlos), a predicted-
//    blocked signal that was tracked counts as NLOS times p_blocked_tracked. The re-solved residual
//    of a truly LOS signal is 0 + noise; of a truly NLOS one the extra path of 1, 2 or 3 wall
//    reflections (image method), the trench's count with p_same_reflections, the others sharing
//    the rest (walls are not flat-topped: a lower stretch lets a path of fewer bounces over); of a
//    predicted-blocked one any value in the outlier range (a path the trench does not know: were
//    it a mixture of the three, blocking would explain every residual and the walls would grow).
//    Noise: code noise growing as 1/sqrt(C/N0), a floor for model errors, a share of the extra path,
//    in a mixture with a uniform outlier density. The trench's angles are scale-free (W and H
//    scaled together predict the same classes): the C/N0 looks fix the ratios and P, the extra
//    paths (which scale with W) fix the street's size.
// 3. The search: log-likelihood + prior_weight x log Gaussian prior toward the given numbers. A
//    coarse grid W x H_left x H_right at three P on a subsample; from its best three distinct cells
//    and the given numbers a compass search over W, H_left, H_right, P and the common scale of
//    (W, H) (the ridge the scale invariance leaves), steps halved down to the fine steps, on all
//    observations.
// 4. The spread: a delete-a-group jackknife over passes (the observations of one pass share the
//    vehicle's lane, time and errors; they are not independent), each refit by the same compass
//    search from the estimate; floored by the fine steps.
//
// Honest limits: the trench is an infinite straight street of continuous walls; gaps, side streets
// and roofs of different heights along the section are averaged into one H per side, and a fix that
// lands in the wrong section (near a junction) brings another street's sky: what is learned is the
// trench that best predicts the signals seen there, which is not always the surveyed one. A section
// passed in one direction only cannot tell P from the heights well (the prior holds it). Where few
// epochs have enough strong signals (deep, narrow streets) the size rests on few residuals.
#include "tolling/trench/section_learn.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "gnss/urban_trench/visibility_mask.hpp"

namespace urbantoll::trench {

// Why the defaults of LearnOptions are what they are:
// - W 6-60 m step 3, H 0-45 m step 3 (above the antenna): from a lane between garden walls to a
//   boulevard with its pavements; H up to a 15-storey block. The coarse steps are about a tenth of the
//   values (a 3 m wider street moves a 20 m wall's critical elevation by ~4 degrees), fine enough for
//   the compass search to start in the right basin; the fine steps (0.25 m) are below what the data
//   resolve (the jackknife spread is larger), so the search never stops on its own resolution.
// - P to 0.01 of W: 0.3 m across a 30 m street, a tenth of a lane.
// - min_passes 3, min_observations 100: one pass sees the sky from one place at one time, with one
//   vehicle's errors; three give the jackknife something to compare and both directions a chance.
//   100 signals are about 20 epochs of 5 signals, the fewest for which the fit is not the prior.
// - epoch_spacing_s 2 s: consecutive epochs of a pass see the same satellites from the same lane
//   (the sky moves 0.01 degree per second); their fading and code noise decorrelate within a second
//   (the simulator's DLL noise: 0.5 s), so 2 s keeps the information and halves the cost at 1 Hz.
// - max_coarse_observations 1500: the coarse grid (19 x 16 x 16 cells x 3 P) costs ~ 70 ns per signal
//   and cell; 1500 signals keep it near a second per section and still show the basins.
// - los_quantile 0.9, 10 bins of >= 20, law_drop_db 2: in a street most strong signals are direct
//   and a reflection only loses power, so the top decile of a bin is direct unless nine in ten of its
//   signals are reflected (the low bins of a deep street: 2 dB under the line, they are dropped);
//   the direct signal's own spread (fading ~1 dB) puts the quantile ~1.3 dB above its mean.
// - nlos_deficit_db 5: between a direct signal (at most ~2 dB under the law) and one reflection (the
//   simulator: -7 dB; measured losses of one reflection are 3-10 dB, Groves' NLOS studies).
// - p_looks_nlos_if_los 0.1, p_looks_los_if_nlos 0.1: a direct signal with a reflected copy fades
//   by up to ~5 dB when the two cancel; a reflection off glass keeps most of its strength.
// - p_trench_los_if_nlos 0.2, p_trench_nlos_if_los 0.05: at the true sections and the vehicles' own
//   fixes, the simulator's Grands Boulevards sees 24 % of the signals the trench calls NLOS or
//   blocked arrive direct (junction mouths, gaps, fixes in the neighbouring section) and 8 % of
//   those it calls LOS reflected; 0.2 / 0.05 for the street interiors the learner is for.
// - p_same_reflections 0.8: there, a third of the signals the trench gives two reflections arrive
//   over one; in a model world (the unit tests) 0.8 costs 3 % of W against the exact 1.0 and 0.5
//   costs 10 %.
// - p_blocked_tracked 1: the trench's blocked region is where its three-bounce model gives out, not
//   where signals stop: a fifth of the signals tracked in the simulator's narrow streets are there.
//   A hypothesis that blocks too much already pays through the looks and the residuals.
// - residual_sigma_40_m 1 m: the code noise of a 0.5-chip DLL at 40 dB-Hz (0.47 m at 47, 5.9 m at
//   25: thermal noise grows as 1/sqrt(C/N0), i.e. 10^(dC/N0 / 20)).
// - residual_floor_m 2 m, residual_extra_fraction 0.15: the broadcast ionosphere leaves ~50 % of a
//   few metres, the facades are not the trench's planes (NlosCorrectionOptions: 2 m and 15 %).
// - residual_outlier_probability 0.05 over 300 m: a cycle of the code loop, a signal off a building
//   across the junction: a residual the trench cannot explain must not outweigh the hundreds that
//   it can.
// - prior_weight 1 with sigmas 10 m / 10 m / 0.25: a plain Gaussian prior, weak against hundreds of
//   signals, holding the numbers where the data say nothing (an open side, one direction of travel).
// - jackknife_groups 8: enough for a spread, cheap (8 refits from the estimate).

namespace {

constexpr double kLn10 = 2.302585092994046;
// The compass search starts at half the coarse steps; P starts at this step.
constexpr double kLateralStartStep = 0.05;
// The scale move's start step (a share of W and H at once) and its finest step.
constexpr double kScaleStartStep = 0.08;
constexpr double kScaleFineStep = 0.005;
// Coarse cells the compass search starts from: the best and the next best that lie at least two
// coarse steps away in some parameter (another basin).
constexpr int kStartCells = 3;
// Rank of H^T S^-1 H: a reciprocal condition number below this is a singular epoch geometry.
constexpr double kMinRcond = 1e-9;
// An epoch is re-solved on its strong signals only when their PDOP is at most this. The strong
// signals of a street lie along it, so their geometry is poor (PDOP 5-15 is common in a canyon);
// only the near-singular ones are refused: the mixture's outlier share takes the rest.
constexpr double kMaxStrongPdop = 20.0;

/// The parameters of one hypothesis.
struct Theta {
  double w = 20.0, hl = 15.0, hr = 15.0, p = 0.5;
};

/// One section's data, ready for the likelihood.
struct Prepared {
  gnss::StreetSection base;
  std::vector<double> az, el;
  std::vector<unsigned char> looks_nlos;
  std::vector<double> r_strong;  // residual against the epoch's strong signals (NaN = none)
  std::vector<double> s0_2;      // its noise variance without the extra-path share
  struct Epoch {
    int first = 0, n = 0;  // observations [first, first + n)
    int group = 0;         // jackknife group
    bool reversed = false;
  };
  std::vector<Epoch> epochs;
  std::int64_t observations = 0;
  std::int64_t residuals = 0;  // signals with an r_strong
};

struct Stats {
  std::int64_t n = 0, agree = 0, nlos = 0, los = 0, los_looks_nlos = 0, nlos_looks_los = 0;
  std::vector<double> resid_abs;  // |observed - predicted| of the signals with a residual
};

/// The extra lengths of the paths of 1, 2, 3 wall reflections in the trench (image method, as
/// gnss::predict_signal unfolds them, whether or not the walls' tops let them through): the final
/// image lies d - near metres across the street, d = far + W (1), near + 2 W (2), far + 3 W (3).
void reflection_paths(const gnss::StreetSection& s, double lateral_p, double az, double el,
                      std::array<double, 3>& out) {
  const double sin_beta = std::sin(az - s.azimuth_rad);
  const double p = std::clamp(lateral_p, 0.0, 1.0);
  const double near = (sin_beta < 0.0 ? p : 1.0 - p) * s.width_m;
  const double far = s.width_m - near;
  const double c = std::cos(el) * std::abs(sin_beta);
  out[0] = 2.0 * far * c;
  out[1] = 2.0 * s.width_m * c;
  out[2] = (2.0 * far + 2.0 * s.width_m) * c;
}

/// The evidence model (the comment at the top of this file): per signal a latent true class with
/// the trench's prediction as its prior, the C/N0 look and the residual as its measurements.
class Likelihood {
 public:
  Likelihood(const Prepared& d, const LearnOptions& o) : d_(d), o_(o) {
    log_blocked_ = std::log(o.p_blocked_tracked);
    log_outlier_ = std::log(o.residual_outlier_probability / o.residual_outlier_range_m);
    inlier_ = 1.0 - o.residual_outlier_probability;
    unknown_density_ = 1.0 / o.residual_outlier_range_m;
    same_w_ = o.p_same_reflections;
    other_w_ = 0.5 * (1.0 - o.p_same_reflections);
  }

  /// Log-likelihood of the epochs whose group is not `skip_group` (-1: all); every `stride`-th.
  double operator()(const Theta& t, int skip_group = -1, int stride = 1, Stats* stats = nullptr) const {
    gnss::StreetSection s = d_.base;
    s.width_m = t.w;
    s.height_left_m = t.hl;
    s.height_right_m = t.hr;
    constexpr std::size_t kMax = 64;
    std::array<double, kMax> nlos_post{}, mean_bias{};
    std::array<std::array<double, 3>, kMax> path{}, path_w{};  // extra path and weight of 1, 2, 3 reflections
    std::array<gnss::SignalClass, kMax> cls{};
    const double a = o_.p_looks_nlos_if_los, b = o_.p_looks_los_if_nlos;
    double total = 0.0;
    for (std::size_t e = 0; e < d_.epochs.size(); e += static_cast<std::size_t>(stride)) {
      const Prepared::Epoch& ep = d_.epochs[e];
      if (ep.group == skip_group) continue;
      const double lateral = ep.reversed ? 1.0 - t.p : t.p;
      for (int k = 0; k < ep.n; ++k) {
        const int i = ep.first + k;
        const gnss::SignalPrediction pr = gnss::predict_signal(s, lateral, d_.az[i], d_.el[i]);
        const bool looks = d_.looks_nlos[i] != 0;
        cls[k] = pr.signal_class;
        // P(truly NLOS | prediction), then the C/N0 look: P(look | prediction) and the posterior.
        const double prior_nlos = pr.signal_class == gnss::SignalClass::Los ? o_.p_trench_nlos_if_los
                                                                            : 1.0 - o_.p_trench_los_if_nlos;
        const double l_nlos = looks ? 1.0 - b : b, l_los = looks ? a : 1.0 - a;
        const double p_look = prior_nlos * l_nlos + (1.0 - prior_nlos) * l_los;
        total += std::log(p_look);
        if (pr.signal_class == gnss::SignalClass::Blocked) total += log_blocked_;
        nlos_post[k] = prior_nlos * l_nlos / p_look;
        // A truly NLOS signal arrives over 1, 2 or 3 reflections: the trench's count most likely
        // (its walls are not flat-topped: a lower stretch lets a path of fewer bounces over).
        reflection_paths(s, lateral, d_.az[i], d_.el[i], path[k]);
        const int kr = pr.signal_class == gnss::SignalClass::Nlos ? pr.reflections : 0;
        double mean_path = 0.0;
        for (int j = 0; j < 3; ++j) {
          path_w[k][j] = kr == 0 ? 1.0 / 3.0 : (j + 1 == kr ? same_w_ : other_w_);
          mean_path += path_w[k][j] * path[k][j];
        }
        mean_bias[k] = nlos_post[k] * mean_path;
        if (stats) {
          ++stats->n;
          const bool predicted_nlos = pr.signal_class != gnss::SignalClass::Los;
          if (predicted_nlos == looks) ++stats->agree;
          if (predicted_nlos) {
            ++stats->nlos;
            if (!looks) ++stats->nlos_looks_los;
          } else {
            ++stats->los;
            if (looks) ++stats->los_looks_nlos;
          }
        }
      }
      if (!o_.use_residuals) continue;
      for (int k = 0; k < ep.n; ++k) {
        const int i = ep.first + k;
        const double r = d_.r_strong[i];
        if (std::isnan(r)) continue;
        const double dens_los = normal(r, d_.s0_2[i]);
        // Truly NLOS: over 1, 2 or 3 reflections; predicted blocked, over a path the trench does
        // not know (any extra in the outlier range).
        double dens_nlos = unknown_density_;
        if (cls[k] != gnss::SignalClass::Blocked) {
          dens_nlos = 0.0;
          for (int j = 0; j < 3; ++j) {
            const double share = o_.residual_extra_fraction * path[k][j];
            dens_nlos += path_w[k][j] * normal(r - path[k][j], d_.s0_2[i] + share * share);
          }
        }
        const double dens = inlier_ * ((1.0 - nlos_post[k]) * dens_los + nlos_post[k] * dens_nlos);
        const double lg = dens > 0.0 ? std::log(dens) : -1e300;
        const double hi = std::max(lg, log_outlier_), lo = std::min(lg, log_outlier_);
        total += hi + std::log1p(std::exp(lo - hi));
        if (stats) {
          const double z = nlos_post[k] > 0.5 ? r - mean_bias[k] / nlos_post[k] : r;
          stats->resid_abs.push_back(std::abs(z));
        }
      }
    }
    return total;
  }

 private:
  static double normal(double z, double var) {
    return std::exp(-0.5 * z * z / var) / std::sqrt(2.0 * std::numbers::pi * var);
  }

  const Prepared& d_;
  const LearnOptions& o_;
  double log_blocked_ = 0.0, log_outlier_ = 0.0, inlier_ = 0.0, unknown_density_ = 0.0, same_w_ = 0.0,
         other_w_ = 0.0;
};

/// The bounds of each parameter for one section.
struct Bounds {
  double w_lo, w_hi, h_lo, h_hi, p_lo, p_hi;
  Theta clamp(Theta t, bool per_side) const {
    t.w = std::clamp(t.w, w_lo, w_hi);
    t.hl = std::clamp(t.hl, h_lo, h_hi);
    t.hr = per_side ? std::clamp(t.hr, h_lo, h_hi) : t.hl;
    t.p = std::clamp(t.p, p_lo, p_hi);
    return t;
  }
};

class Objective {
 public:
  Objective(const Likelihood& ll, const LearnOptions& o, const Theta& prior, const Theta& prior_sigma)
      : ll_(ll), o_(o), prior_(prior), sigma_(prior_sigma) {}
  double prior(const Theta& t) const {
    if (o_.prior_weight <= 0.0) return 0.0;
    const auto sq = [](double x, double s) { return (x / s) * (x / s); };
    double q = sq(t.w - prior_.w, sigma_.w) + sq(t.hl - prior_.hl, sigma_.hl);
    if (o_.per_side_heights) q += sq(t.hr - prior_.hr, sigma_.hr);
    if (o_.learn_lateral) q += sq(t.p - prior_.p, sigma_.p);
    return -0.5 * o_.prior_weight * q;
  }
  double operator()(const Theta& t, int skip_group = -1, int stride = 1) const {
    return ll_(t, skip_group, stride) + prior(t);
  }

 private:
  const Likelihood& ll_;
  const LearnOptions& o_;
  Theta prior_, sigma_;
};

/// Compass search from `start` (its value `f0`): moves along W, H_left, H_right, P and the common
/// scale of (W, H_left, H_right); the best improving move of a round is taken; no improvement halves
/// the steps; stops when every step is at its finest.
Theta compass_search(const Objective& f, Theta t, double f0, const Bounds& bounds, const LearnOptions& o,
                     double start_w, double start_h, int skip_group, double* f_out) {
  double sw = start_w, sh = start_h, sp = o.learn_lateral ? kLateralStartStep : 0.0, ss = kScaleStartStep;
  double best = f0;
  for (int round = 0; round < 400; ++round) {
    Theta best_t = t;
    double best_f = best;
    const auto try_move = [&](Theta c) {
      c = bounds.clamp(c, o.per_side_heights);
      const double v = f(c, skip_group);
      if (v > best_f) {
        best_f = v;
        best_t = c;
      }
    };
    for (int sign : {-1, 1}) {
      Theta c = t;
      c.w += sign * sw;
      try_move(c);
      c = t;
      c.hl += sign * sh;
      if (!o.per_side_heights) c.hr = c.hl;
      try_move(c);
      if (o.per_side_heights) {
        c = t;
        c.hr += sign * sh;
        try_move(c);
      }
      if (sp > 0.0) {
        c = t;
        c.p += sign * sp;
        try_move(c);
      }
      c = t;
      const double k = 1.0 + sign * ss;
      c.w *= k;
      c.hl *= k;
      c.hr *= k;
      try_move(c);
    }
    if (best_f > best) {
      t = best_t;
      best = best_f;
      continue;
    }
    const bool finest = sw <= o.width_fine_m && sh <= o.height_fine_m &&
                        (!o.learn_lateral || sp <= o.lateral_fine) && ss <= kScaleFineStep;
    if (finest) break;
    sw = std::max(0.5 * sw, o.width_fine_m);
    sh = std::max(0.5 * sh, o.height_fine_m);
    if (o.learn_lateral) sp = std::max(0.5 * sp, o.lateral_fine);
    ss = std::max(0.5 * ss, kScaleFineStep);
  }
  if (f_out) *f_out = best;
  return t;
}

/// Grid values lo, lo + step, ..., up to hi (hi included when it falls on the grid).
std::vector<double> grid(double lo, double hi, double step) {
  std::vector<double> v;
  const int n = static_cast<int>(std::floor((hi - lo) / step + 1e-9));
  for (int i = 0; i <= n; ++i) v.push_back(lo + i * step);
  return v;
}

/// The epoch re-solved on its strong signals (used in the solution, looking LOS; weighted by the
/// learner's noise variances `noise_var`): the least-squares step dx that takes the solver's
/// solution to theirs, applied to the residuals of the others, r' = r - h dx: against a solution of
/// direct signals, a reflected signal's residual is its extra path (the solver's own solution
/// absorbed part of it). NaN for the strong signals, for the others when the epoch has fewer strong
/// signals than unknowns (or only strong ones) or their geometry is near-singular, for a signal
/// whose clock no strong signal shares.
void strong_residuals(std::span<const SatObservation> obs, std::span<const unsigned char> looks_nlos,
                      std::span<const double> noise_var, std::vector<double>& out) {
  const int n = static_cast<int>(obs.size());
  const std::size_t first = out.size();
  out.resize(first + obs.size(), std::numeric_limits<double>::quiet_NaN());
  const auto strong = [&](int i) {
    const auto& o = obs[static_cast<std::size_t>(i)];
    return o.used && !looks_nlos[static_cast<std::size_t>(i)] && std::isfinite(o.residual_m);
  };
  std::vector<int> clocks;
  int count = 0;
  for (int i = 0; i < n; ++i)
    if (strong(i)) {
      ++count;
      const int c = obs[static_cast<std::size_t>(i)].clock;
      if (std::find(clocks.begin(), clocks.end(), c) == clocks.end()) clocks.push_back(c);
    }
  const int u = 3 + static_cast<int>(clocks.size());
  if (count < u || count == n) return;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, u);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(n), r = Eigen::VectorXd::Zero(n);
  std::vector<bool> has_clock(static_cast<std::size_t>(n), false);
  for (int i = 0; i < n; ++i) {
    const auto& o = obs[static_cast<std::size_t>(i)];
    const double ce = std::cos(o.elevation_rad);
    // d(range)/d(east, north, up) = -line of sight; the clock adds 1.
    h(i, 0) = -ce * std::sin(o.azimuth_rad);
    h(i, 1) = -ce * std::cos(o.azimuth_rad);
    h(i, 2) = -std::sin(o.elevation_rad);
    const auto c = std::find(clocks.begin(), clocks.end(), o.clock);
    if (c != clocks.end()) {
      h(i, 3 + static_cast<int>(c - clocks.begin())) = 1.0;
      has_clock[static_cast<std::size_t>(i)] = true;
    }
    if (strong(i)) {
      w(i) = 1.0 / noise_var[static_cast<std::size_t>(i)];
      r(i) = o.residual_m;
    }
  }
  const Eigen::MatrixXd hw = h.transpose() * w.asDiagonal();  // u x n
  const Eigen::LDLT<Eigen::MatrixXd> ldlt(hw * h);
  if (ldlt.info() != Eigen::Success || !(ldlt.rcond() > kMinRcond)) return;
  // The strong signals' own geometry (unweighted): a near-singular one turns their noise into
  // tens of metres.
  Eigen::MatrixXd hs(count, u);
  for (int i = 0, row = 0; i < n; ++i)
    if (strong(i)) hs.row(row++) = h.row(i);
  const Eigen::MatrixXd q = (hs.transpose() * hs).inverse();
  if (!(q.topLeftCorner<3, 3>().trace() <= kMaxStrongPdop * kMaxStrongPdop)) return;
  const Eigen::VectorXd dx = ldlt.solve(hw * r);
  for (int i = 0; i < n; ++i) {
    const auto& o = obs[static_cast<std::size_t>(i)];
    if (strong(i) || !has_clock[static_cast<std::size_t>(i)] || !std::isfinite(o.residual_m)) continue;
    out[first + static_cast<std::size_t>(i)] = o.residual_m - h.row(i).dot(dx);
  }
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  const std::size_t k = std::min(
      v.size() - 1, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1) + 0.5)));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

/// The observations of one section, spaced, grouped by epoch, with their evidence.
Prepared prepare(const SectionRecord& rec, std::span<const SatObservation> obs, const Cn0Law& law,
                 const LearnOptions& o) {
  Prepared d;
  d.base = rec.model;
  // Epochs in input order, keyed by (pass, epoch); a pass keeps an epoch when it is at least
  // epoch_spacing_s after the last one kept.
  std::map<std::pair<int, std::int64_t>, std::vector<std::size_t>> by_epoch;
  for (std::size_t i = 0; i < obs.size(); ++i) by_epoch[{obs[i].pass, obs[i].epoch}].push_back(i);
  struct Key {
    int pass;
    double time;
    std::int64_t epoch;
  };
  std::vector<Key> keys;
  keys.reserve(by_epoch.size());
  for (const auto& [k, idx] : by_epoch) keys.push_back({k.first, obs[idx.front()].time_s, k.second});
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    return a.pass != b.pass ? a.pass < b.pass : (a.time != b.time ? a.time < b.time : a.epoch < b.epoch);
  });
  std::vector<int> passes;
  int last_pass = std::numeric_limits<int>::min();
  double last_time = 0.0;
  for (const Key& k : keys) {
    if (k.pass == last_pass && k.time - last_time < o.epoch_spacing_s - 1e-6) continue;
    if (k.pass != last_pass) passes.push_back(k.pass);
    last_pass = k.pass;
    last_time = k.time;
    const auto& idx = by_epoch.at({k.pass, k.epoch});
    if (idx.size() > 64) continue;  // more signals than an epoch holds: not ours
    Prepared::Epoch ep;
    ep.first = static_cast<int>(d.az.size());
    ep.n = static_cast<int>(idx.size());
    ep.group = static_cast<int>(passes.size() - 1);  // the pass's rank for now
    ep.reversed = obs[idx.front()].reversed;
    std::vector<SatObservation> sats;
    for (std::size_t i : idx) {
      const SatObservation& s = obs[i];
      sats.push_back(s);
      d.az.push_back(s.azimuth_rad);
      d.el.push_back(s.elevation_rad);
      d.looks_nlos.push_back(law.at(s.elevation_rad) - s.cn0_dbhz > o.nlos_deficit_db ? 1 : 0);
      const double code = o.residual_sigma_40_m * std::exp(kLn10 * (40.0 - s.cn0_dbhz) / 20.0);
      d.s0_2.push_back(code * code + o.residual_floor_m * o.residual_floor_m);
    }
    if (o.use_residuals) {
      const auto from = static_cast<std::size_t>(ep.first);
      strong_residuals(sats, std::span<const unsigned char>(d.looks_nlos).subspan(from),
                       std::span<const double>(d.s0_2).subspan(from), d.r_strong);
    } else {
      d.r_strong.resize(d.az.size(), std::numeric_limits<double>::quiet_NaN());
    }
    d.epochs.push_back(ep);
  }
  d.observations = static_cast<std::int64_t>(d.az.size());
  d.residuals = std::count_if(d.r_strong.begin(), d.r_strong.end(), [](double v) { return !std::isnan(v); });
  // Jackknife groups: the passes dealt round-robin.
  const int groups = std::max(1, std::min<int>(o.jackknife_groups, static_cast<int>(passes.size())));
  for (auto& ep : d.epochs) ep.group %= groups;
  return d;
}

int count_passes(std::span<const SatObservation> obs) {
  std::vector<int> p;
  p.reserve(obs.size());
  for (const auto& o : obs) p.push_back(o.pass);
  std::sort(p.begin(), p.end());
  return static_cast<int>(std::unique(p.begin(), p.end()) - p.begin());
}

bool selected(const SectionRecord& r, LearnSelection s) {
  if (s == LearnSelection::All) return true;
  return r.model.height_guessed || (r.model.height_left_m <= 0.0 && r.model.height_right_m <= 0.0);
}

}  // namespace

const char* to_string(LearnSelection s) { return s == LearnSelection::All ? "all" : "guessed"; }

LearnSelection learn_selection_from_string(const std::string& s) {
  if (s == "all") return LearnSelection::All;
  if (s == "guessed") return LearnSelection::Guessed;
  throw std::invalid_argument("selection must be all or guessed, not '" + s + "'");
}

const char* to_string(LearnOutcome o) {
  switch (o) {
    case LearnOutcome::Learned:
      return "learned";
    case LearnOutcome::NotSelected:
      return "not-selected";
    case LearnOutcome::FewPasses:
      return "few-passes";
    case LearnOutcome::FewObservations:
      return "few-observations";
  }
  return "?";
}

std::string LearnOptions::validate() const {
  const auto finite = [](double v) { return std::isfinite(v); };
  if (!(finite(width_min_m) && width_min_m > 0.0 && finite(width_max_m) && width_max_m >= width_min_m))
    return "the width range must satisfy 0 < width_min_m <= width_max_m";
  if (!(finite(height_min_m) && height_min_m >= 0.0 && finite(height_max_m) && height_max_m >= height_min_m))
    return "the height range must satisfy 0 <= height_min_m <= height_max_m";
  if (!(width_step_m > 0.0 && height_step_m > 0.0 && width_fine_m > 0.0 && height_fine_m > 0.0 &&
        lateral_fine > 0.0 && finite(width_step_m) && finite(height_step_m)))
    return "grid steps and fine steps must be > 0";
  if (width_fine_m > width_step_m || height_fine_m > height_step_m)
    return "the fine steps must not exceed the coarse steps";
  if ((width_max_m - width_min_m) / width_step_m > 1000.0 ||
      (height_max_m - height_min_m) / height_step_m > 1000.0)
    return "the coarse grid has more than 1000 values along W or H";
  if (lateral_fine > 0.25) return "lateral_fine must be <= 0.25";
  if (min_passes < 1) return "min_passes must be >= 1";
  if (min_observations < 1) return "min_observations must be >= 1";
  if (!(epoch_spacing_s >= 0.0 && finite(epoch_spacing_s))) return "epoch_spacing_s must be >= 0";
  if (max_coarse_observations < 1) return "max_coarse_observations must be >= 1";
  if (!(los_quantile > 0.5 && los_quantile < 1.0)) return "los_quantile must be in (0.5, 1)";
  if (law_bins < 1 || law_min_per_bin < 1) return "law_bins and law_min_per_bin must be >= 1";
  if (!(law_drop_db > 0.0 && finite(law_drop_db))) return "law_drop_db must be > 0";
  if (!(nlos_deficit_db > 0.0 && finite(nlos_deficit_db))) return "nlos_deficit_db must be > 0";
  const auto prob = [](double p) { return p > 0.0 && p < 0.5; };
  if (!prob(p_looks_nlos_if_los) || !prob(p_looks_los_if_nlos) || !prob(p_trench_los_if_nlos) ||
      !prob(p_trench_nlos_if_los))
    return "the confusion probabilities must be in (0, 0.5): evidence no better than a coin is no evidence";
  if (!(p_blocked_tracked > 0.0 && p_blocked_tracked <= 1.0)) return "p_blocked_tracked must be in (0, 1]";
  if (!(p_same_reflections >= 0.0 && p_same_reflections <= 1.0))
    return "p_same_reflections must be in [0, 1]";
  if (!(residual_sigma_40_m > 0.0 && residual_floor_m >= 0.0 && residual_extra_fraction >= 0.0 &&
        finite(residual_sigma_40_m) && finite(residual_floor_m) && finite(residual_extra_fraction)))
    return "residual_sigma_40_m must be > 0, residual_floor_m and residual_extra_fraction >= 0";
  if (!(residual_outlier_probability > 0.0 && residual_outlier_probability < 1.0))
    return "residual_outlier_probability must be in (0, 1)";
  if (!(residual_outlier_range_m > 0.0 && finite(residual_outlier_range_m)))
    return "residual_outlier_range_m must be > 0";
  if (!(prior_weight >= 0.0 && finite(prior_weight))) return "prior_weight must be >= 0";
  if (!(prior_width_sigma_m > 0.0 && prior_height_sigma_m > 0.0 && prior_lateral_sigma > 0.0))
    return "the prior sigmas must be > 0";
  if (jackknife_groups < 2) return "jackknife_groups must be >= 2";
  if (threads < 0) return "threads must be >= 0";
  return "";
}

std::string PassOptions::validate() const {
  if (min_pass_epochs < 1) return "min_pass_epochs must be >= 1";
  if (!(max_gap_s > 0.0)) return "max_gap_s must be > 0";
  return "";
}

double Cn0Law::at(double elevation_rad) const {
  return horizon_dbhz + (zenith_dbhz - horizon_dbhz) * std::sin(elevation_rad);
}

Cn0Law fit_los_cn0_law(std::span<const SatObservation> obs, const LearnOptions& o) {
  if (obs.empty()) throw std::invalid_argument("fit_los_cn0_law: no observation");
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  std::vector<std::vector<double>> bins(static_cast<std::size_t>(o.law_bins));
  std::vector<double> sum_x(bins.size(), 0.0);
  std::vector<double> all;
  for (const auto& s : obs) {
    if (!(s.cn0_dbhz > 0.0) || !std::isfinite(s.elevation_rad)) continue;
    const double x = std::clamp(std::sin(s.elevation_rad), 0.0, 1.0);
    const auto b = std::min(bins.size() - 1, static_cast<std::size_t>(x * static_cast<double>(bins.size())));
    bins[b].push_back(s.cn0_dbhz);
    sum_x[b] += x;
    all.push_back(s.cn0_dbhz);
  }
  Cn0Law law;
  law.observations = static_cast<std::int64_t>(all.size());
  if (all.empty()) throw std::invalid_argument("fit_los_cn0_law: no observation with a C/N0");
  // One point per bin that has enough signals, each counting once (the law must hold across the
  // sky, not only where most signals are). A bin's quantile can only be pulled down (by reflected
  // signals), never up: the bins more than law_drop_db below the line are dropped and the line
  // refitted, until none is.
  struct Point {
    double x, y;
    bool in = true;
  };
  std::vector<Point> pts;
  for (std::size_t b = 0; b < bins.size(); ++b) {
    if (static_cast<int>(bins[b].size()) < o.law_min_per_bin) continue;
    pts.push_back({sum_x[b] / static_cast<double>(bins[b].size()), quantile(bins[b], o.los_quantile)});
  }
  double slope = 0.0, intercept = quantile(all, o.los_quantile);
  const auto fit_line = [&](double& a, double& k) {
    double n = 0.0, sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0;
    for (const Point& p : pts) {
      if (!p.in) continue;
      n += 1.0;
      sx += p.x;
      sy += p.y;
      sxx += p.x * p.x;
      sxy += p.x * p.y;
    }
    const double var = n > 0.0 ? sxx / n - (sx / n) * (sx / n) : 0.0;
    if (n < 2.0 || !(var > 1e-12)) return false;
    k = std::max(0.0, (sxy / n - (sx / n) * (sy / n)) / var);
    a = sy / n - k * sx / n;
    return true;
  };
  if (fit_line(intercept, slope)) {
    for (std::size_t round = 0; round < pts.size(); ++round) {
      bool dropped = false;
      std::vector<Point> keep = pts;
      for (Point& p : pts)
        if (p.in && p.y < intercept + slope * p.x - o.law_drop_db) {
          p.in = false;
          dropped = true;
        }
      double a = intercept, k = slope;
      if (!dropped) break;
      if (!fit_line(a, k)) {
        pts = keep;  // fewer than two bins would be left: keep the last line
        break;
      }
      intercept = a;
      slope = k;
    }
  }
  for (const Point& p : pts) law.bins += p.in ? 1 : 0;
  law.horizon_dbhz = intercept;
  law.zenith_dbhz = intercept + slope;
  return law;
}

SectionFit fit_section(const SectionRecord& rec, std::span<const SatObservation> obs, const Cn0Law& law,
                       const LearnOptions& o) {
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  SectionFit fit;
  fit.section = rec.model.index;
  const gnss::StreetSection& m = rec.model;
  fit.width_m = m.width_m;
  fit.height_left_m = m.height_left_m;
  fit.height_right_m = m.height_right_m;
  fit.lateral_p = m.lateral_p;
  fit.passes = count_passes(obs);
  if (fit.passes < o.min_passes) {
    fit.outcome = LearnOutcome::FewPasses;
    fit.observations = static_cast<std::int64_t>(obs.size());
    return fit;
  }
  const Prepared d = prepare(rec, obs, law, o);
  fit.observations = d.observations;
  fit.epochs = static_cast<std::int64_t>(d.epochs.size());
  if (d.observations < o.min_observations) {
    fit.outcome = LearnOutcome::FewObservations;
    return fit;
  }
  const Likelihood ll(d, o);
  Bounds bounds{o.width_min_m,
                o.width_max_m,
                o.height_min_m,
                o.height_max_m,
                std::clamp(std::min(m.lateral_min_p, m.lateral_max_p), 0.0, 1.0),
                std::clamp(std::max(m.lateral_min_p, m.lateral_max_p), 0.0, 1.0)};
  const Theta given = bounds.clamp(
      {m.width_m, m.height_left_m, o.per_side_heights ? m.height_right_m : m.height_left_m, m.lateral_p},
      o.per_side_heights);
  const Theta sigma{
      std::max(o.prior_width_sigma_m, m.width_sigma_m), std::max(o.prior_height_sigma_m, m.height_sigma_m),
      std::max(o.prior_height_sigma_m, m.height_sigma_m), std::max(o.prior_lateral_sigma, m.lateral_sigma_p)};
  const Objective f(ll, o, given, sigma);

  // Coarse grid on an even subsample of the epochs: W x H_left x H_right, at the given P and (when
  // P is learned) at a quarter and three quarters across the carriageway.
  const int stride = static_cast<int>(std::max<std::int64_t>(
      1, (d.observations + o.max_coarse_observations - 1) / o.max_coarse_observations));
  const std::vector<double> ws = grid(o.width_min_m, o.width_max_m, o.width_step_m);
  const std::vector<double> hs = grid(o.height_min_m, o.height_max_m, o.height_step_m);
  std::vector<double> ps{given.p};
  if (o.learn_lateral)
    for (double q : {0.25, 0.75}) ps.push_back(bounds.p_lo + q * (bounds.p_hi - bounds.p_lo));
  struct Cell {
    double value;
    Theta t;
  };
  std::vector<Cell> cells;
  for (double p : ps)
    for (double w : ws)
      for (double hl : hs)
        for (double hr : o.per_side_heights ? hs : std::vector<double>{0.0}) {
          const Theta t{w, hl, o.per_side_heights ? hr : hl, p};
          cells.push_back({f(t, -1, stride), t});
        }
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return a.value > b.value; });
  std::vector<Theta> starts;
  for (const Cell& c : cells) {
    const bool distinct = std::all_of(starts.begin(), starts.end(), [&](const Theta& s) {
      return std::abs(s.w - c.t.w) >= 2.0 * o.width_step_m - 1e-9 ||
             std::abs(s.hl - c.t.hl) >= 2.0 * o.height_step_m - 1e-9 ||
             std::abs(s.hr - c.t.hr) >= 2.0 * o.height_step_m - 1e-9 || s.p != c.t.p;
    });
    if (distinct) starts.push_back(c.t);
    if (static_cast<int>(starts.size()) >= kStartCells) break;
  }
  starts.push_back(given);  // the given numbers may already be the best
  // Compass search from each start on all epochs.
  Theta best = given;
  double best_f = -std::numeric_limits<double>::infinity();
  for (const Theta& s : starts) {
    double v = 0.0;
    const Theta t =
        compass_search(f, s, f(s), bounds, o, 0.5 * o.width_step_m, 0.5 * o.height_step_m, -1, &v);
    if (v > best_f) {
      best_f = v;
      best = t;
    }
  }
  // Jackknife over pass groups.
  const int groups = std::max(1, std::min(o.jackknife_groups, fit.passes));
  std::vector<Theta> jack;
  for (int g = 0; g < groups && groups >= 2; ++g)
    jack.push_back(compass_search(f, best, f(best, g), bounds, o, 0.5 * o.width_step_m, 0.5 * o.height_step_m,
                                  g, nullptr));
  const auto spread = [&](double Theta::*field, double floor) {
    double mean = 0.0, ss = 0.0;
    for (const Theta& t : jack) mean += t.*field;
    if (jack.size() >= 2) {
      mean /= static_cast<double>(jack.size());
      for (const Theta& t : jack) ss += (t.*field - mean) * (t.*field - mean);
      ss *= static_cast<double>(jack.size() - 1) / static_cast<double>(jack.size());
    }
    return std::sqrt(ss + floor * floor);
  };
  fit.outcome = LearnOutcome::Learned;
  fit.width_m = best.w;
  fit.height_left_m = best.hl;
  fit.height_right_m = best.hr;
  fit.lateral_p = best.p;
  fit.width_sigma_m = spread(&Theta::w, o.width_fine_m);
  fit.height_sigma_m = std::max(spread(&Theta::hl, o.height_fine_m), spread(&Theta::hr, o.height_fine_m));
  fit.lateral_sigma_p = o.learn_lateral ? spread(&Theta::p, o.lateral_fine) : m.lateral_sigma_p;
  Stats st;
  const double l_best = ll(best, -1, 1, &st);
  const double l_given = ll(given);
  const double n = static_cast<double>(std::max<std::int64_t>(1, st.n));
  fit.log_likelihood_per_obs = l_best / n;
  fit.gain_per_obs = (l_best - l_given) / n;
  fit.agreement = static_cast<double>(st.agree) / n;
  fit.nlos_predicted = static_cast<double>(st.nlos) / n;
  fit.looks_nlos_if_los =
      st.los > 0 ? static_cast<double>(st.los_looks_nlos) / static_cast<double>(st.los) : 0.0;
  fit.looks_los_if_nlos =
      st.nlos > 0 ? static_cast<double>(st.nlos_looks_los) / static_cast<double>(st.nlos) : 0.0;
  fit.residual_median_m = quantile(st.resid_abs, 0.5);
  fit.residuals = d.residuals;
  return fit;
}

LearnSummary learn_sections(SectionSet& set, const std::vector<std::vector<SatObservation>>& by_section,
                            const LearnOptions& o, const Cn0Law* law_in,
                            std::span<const SatObservation> extra_law_obs) {
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  if (by_section.size() != set.sections.size())
    throw std::invalid_argument("learn_sections: " + std::to_string(by_section.size()) +
                                " observation lists for " + std::to_string(set.sections.size()) +
                                " sections");
  LearnSummary sum;
  sum.sections = static_cast<std::int64_t>(set.sections.size());
  for (const auto& v : by_section) sum.observations += static_cast<std::int64_t>(v.size());
  if (law_in) {
    sum.law = *law_in;
  } else {
    std::vector<SatObservation> all(extra_law_obs.begin(), extra_law_obs.end());
    for (const auto& v : by_section) all.insert(all.end(), v.begin(), v.end());
    if (all.empty()) {
      sum.law = Cn0Law{};  // nothing to learn from; every section is skipped below
    } else {
      sum.law = fit_los_cn0_law(all, o);
    }
  }
  sum.fits.resize(set.sections.size());
  std::vector<std::uint32_t> todo;
  for (std::uint32_t i = 0; i < set.sections.size(); ++i) {
    set.sections[i].model.index = i;
    SectionFit& fit = sum.fits[i];
    fit.section = i;
    const auto& m = set.sections[i].model;
    fit.width_m = m.width_m;
    fit.height_left_m = m.height_left_m;
    fit.height_right_m = m.height_right_m;
    fit.lateral_p = m.lateral_p;
    if (selected(set.sections[i], o.selection))
      todo.push_back(i);
    else
      fit.outcome = LearnOutcome::NotSelected;
  }
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const unsigned nthreads =
      std::max(1u, std::min<unsigned>(o.threads > 0 ? static_cast<unsigned>(o.threads) : hw,
                                      static_cast<unsigned>(std::max<std::size_t>(1, todo.size()))));
  std::atomic<std::size_t> next{0};
  const auto work = [&] {
    for (std::size_t k = next++; k < todo.size(); k = next++) {
      const std::uint32_t i = todo[k];
      sum.fits[i] = fit_section(set.sections[i], by_section[i], sum.law, o);
    }
  };
  if (nthreads == 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < nthreads; ++t) pool.emplace_back(work);
    for (auto& t : pool) t.join();
  }
  double los = 0.0, los_nlos = 0.0, nlos = 0.0, nlos_los = 0.0;
  for (std::uint32_t i = 0; i < set.sections.size(); ++i) {
    const SectionFit& fit = sum.fits[i];
    switch (fit.outcome) {
      case LearnOutcome::NotSelected:
        ++sum.not_selected;
        continue;
      case LearnOutcome::FewPasses:
        ++sum.skipped_few_passes;
        continue;
      case LearnOutcome::FewObservations:
        ++sum.skipped_few_observations;
        continue;
      case LearnOutcome::Learned:
        break;
    }
    ++sum.learned;
    sum.observations_used += fit.observations;
    sum.passes_used += fit.passes;
    const double n = static_cast<double>(fit.observations);
    los += (1.0 - fit.nlos_predicted) * n;
    los_nlos += fit.looks_nlos_if_los * (1.0 - fit.nlos_predicted) * n;
    nlos += fit.nlos_predicted * n;
    nlos_los += fit.looks_los_if_nlos * fit.nlos_predicted * n;
    SectionRecord& r = set.sections[i];
    r.model.width_m = fit.width_m;
    r.model.height_left_m = fit.height_left_m;
    r.model.height_right_m = fit.height_right_m;
    r.model.lateral_p = fit.lateral_p;
    r.model.width_sigma_m = fit.width_sigma_m;
    r.model.height_sigma_m = fit.height_sigma_m;
    r.model.lateral_sigma_p = fit.lateral_sigma_p;
    r.model.height_guessed = false;
    r.origin = SectionOrigin::Learned;
    r.passes = fit.passes;
  }
  sum.looks_nlos_if_los = los > 0.0 ? los_nlos / los : 0.0;
  sum.looks_los_if_nlos = nlos > 0.0 ? nlos_los / nlos : 0.0;
  return sum;
}

std::string LearnSummary::to_string() const {
  std::ostringstream o;
  o.setf(std::ios::fixed);
  o.precision(1);
  o << "sections " << sections << ": learned " << learned << ", not selected " << not_selected
    << ", skipped for too few passes " << skipped_few_passes << ", too few observations "
    << skipped_few_observations << "; observations " << observations << ", used " << observations_used
    << " in " << passes_used << " passes; C/N0 law " << law.horizon_dbhz << " + "
    << (law.zenith_dbhz - law.horizon_dbhz) << " sin(el) dB-Hz (" << law.bins << " bins)";
  o.precision(3);
  o << "; confusion at the fits: looks NLOS if LOS " << looks_nlos_if_los << ", looks LOS if NLOS "
    << looks_los_if_nlos;
  return o.str();
}

std::vector<EpochPlace> assign_passes(const SectionIndex& index, std::span<const VehicleEpoch> epochs,
                                      int& next_pass, const PassOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument(why);
  const std::size_t n = epochs.size();
  std::vector<EpochPlace> out(n);
  std::vector<double> along(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    out[i].epoch = epochs[i].epoch;
    const gnss::SectionMatch mt = index.section_at(epochs[i].ecef_m);
    if (mt.section) {
      out[i].section = static_cast<int>(mt.section->index);
      along[i] = mt.along_m;
    }
  }
  // Runs of one section value (-1 included), cut at time gaps.
  struct Run {
    std::size_t first, end;
    int section;
    bool after_gap;
  };
  const auto gap = [&](std::size_t j) { return epochs[j].time_s - epochs[j - 1].time_s > options.max_gap_s; };
  std::vector<Run> runs;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i + 1;
    while (j < n && out[j].section == out[i].section && !gap(j)) ++j;
    runs.push_back({i, j, out[i].section, i > 0 && gap(i)});
    i = j;
  }
  // Short runs are transparent: dropped, and the long runs around them of one section are one pass.
  const auto is_short = [&](const Run& r) {
    return static_cast<int>(r.end - r.first) < options.min_pass_epochs;
  };
  int open_section = -1;  // the section of the pass being built (-1: none)
  int pass = -1;
  std::vector<std::size_t> members;
  const auto close = [&] {
    if (members.empty()) return;
    double st = 0.0, sa = 0.0, stt = 0.0, sta = 0.0;
    const double k = static_cast<double>(members.size());
    const double t0 = epochs[members.front()].time_s;
    for (std::size_t i : members) {
      const double t = epochs[i].time_s - t0;
      st += t;
      sa += along[i];
      stt += t * t;
      sta += t * along[i];
    }
    const double var = stt / k - (st / k) * (st / k);
    const double slope = var > 0.0 ? (sta / k - (st / k) * (sa / k)) / var : 0.0;
    for (std::size_t i : members) out[i].reversed = slope < 0.0;
    members.clear();
  };
  for (const Run& r : runs) {
    if (r.after_gap) {
      close();
      open_section = -1;
    }
    if (is_short(r)) {
      for (std::size_t i = r.first; i < r.end; ++i) out[i].section = -1;
      continue;
    }
    if (r.section < 0) {  // a long stretch in no section ends the pass
      close();
      open_section = -1;
      continue;
    }
    if (r.section != open_section) {
      close();
      open_section = r.section;
      pass = next_pass++;
    }
    for (std::size_t i = r.first; i < r.end; ++i) {
      out[i].pass = pass;
      members.push_back(i);
    }
  }
  close();
  return out;
}

}  // namespace urbantoll::trench
