#include "gnss/solver/consensus_estimator.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "gnss/frames/frames.hpp"
#include "gnss/solver/snapshot_fix.hpp"

namespace urbantoll::gnss {
namespace {

using RowMask = StaticVector<bool, kMaxSatsPerEpoch>;
using SubsetVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxUnknowns, 1>;

// The RANSAC bound aims at one all-inlier subset with this probability; a trial count below
// kMinTrials would trust a single lucky draw.
constexpr double kAllInlierConfidence = 0.999;
constexpr int kMinTrials = 8;
// A subset step longer than this is a degenerate draw, not a position correction.
constexpr double kMaxSubsetStep_m = 1000.0;

/// Deterministic generator for the consensus search (Marsaglia's xorshift64*), seeded per epoch.
class Xorshift64Star {
 public:
  explicit Xorshift64Star(std::uint64_t seed) : state_(seed ? seed : 0x9E3779B97F4A7C15ull) {}
  std::uint64_t next() {
    state_ ^= state_ >> 12;
    state_ ^= state_ << 25;
    state_ ^= state_ >> 27;
    return state_ * 2685821657736338717ull;
  }
  /// Uniform in [0, 1) from the top 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  std::uint64_t state_;
};

/// Truncated-quadratic (MSAC) cost of residuals `v` (sigmas `sig`) around the best clock of each
/// clock group: the clock is searched among the members' residuals, then refined on its inliers.
class ConsensusCost {
 public:
  ConsensusCost(const StaticVector<int, kMaxSatsPerEpoch>& group, double inlier_sigma)
      : group_(group), t2_(inlier_sigma * inlier_sigma) {}

  double operator()(const ResidualVector& v, const ResidualVector& sig, RowMask& inliers) const {
    const int n = static_cast<int>(v.size());
    inliers.resize(static_cast<std::size_t>(n));
    for (auto& b : inliers) b = false;
    double total = 0.0;
    for (int g = 0; g < kSystemCount; ++g) total += group_cost(g, v, sig, inliers);
    return total;
  }

 private:
  double cost_at(int g, double c, const ResidualVector& v, const ResidualVector& sig) const {
    double cost = 0.0;
    for (int i = 0; i < static_cast<int>(v.size()); ++i) {
      if (group_[i] != g) continue;
      const double z = (v(i) - c) / sig(i);
      cost += std::min(z * z, t2_);
    }
    return cost;
  }

  double group_cost(int g, const ResidualVector& v, const ResidualVector& sig, RowMask& inliers) const {
    const int n = static_cast<int>(v.size());
    double best_cost = 0.0, best_clock = 0.0;
    bool any = false;
    for (int j = 0; j < n; ++j) {
      if (group_[j] != g) continue;
      const double cost = cost_at(g, v(j), v, sig);
      if (!any || cost < best_cost) {
        best_cost = cost;
        best_clock = v(j);
        any = true;
      }
    }
    if (!any) return 0.0;
    // Refine: weighted mean of the inliers of the best candidate.
    double sw = 0.0, swr = 0.0;
    for (int i = 0; i < n; ++i) {
      if (group_[i] != g) continue;
      const double z = (v(i) - best_clock) / sig(i);
      if (z * z < t2_) {
        const double w = 1.0 / (sig(i) * sig(i));
        sw += w;
        swr += w * v(i);
      }
    }
    if (sw > 0.0) {
      const double refined = swr / sw;
      const double cost = cost_at(g, refined, v, sig);
      if (cost <= best_cost) {
        best_cost = cost;
        best_clock = refined;
      }
    }
    for (int i = 0; i < n; ++i) {
      if (group_[i] != g) continue;
      const double z = (v(i) - best_clock) / sig(i);
      inliers[i] = z * z < t2_;
    }
    return best_cost;
  }

  const StaticVector<int, kMaxSatsPerEpoch>& group_;
  double t2_;
};

/// The search over the rows of the all-satellite solution `ref`: subsets are solved as one
/// Gauss-Newton step from it (an offset of 100 m changes the geometry by well under a millimetre
/// at satellite distances), so a trial costs microseconds.
class ConsensusSearch {
 public:
  ConsensusSearch(const MeasurementSet& ms, const WlsSolution& ref, const ConsensusOptions& o, double tow)
      : ref_(ref),
        o_(o),
        rows_(static_cast<int>(ref.residuals.size())),
        cost_(group_, o.inlier_sigma),
        rng_(static_cast<std::uint64_t>(ref.used) * 0x100000001B3ull ^
             static_cast<std::uint64_t>(std::llround(tow * 1000.0))) {
    const int unknowns = static_cast<int>(ref.design_enu.cols());
    for (int r = 0; r < rows_; ++r) group_.push_back(clock_group(ms[ref.row_index[r]].sat.system));
    group_column_.resize(kSystemCount);
    for (auto& c : group_column_) c = -1;
    for (int r = 0; r < rows_; ++r)
      for (int c = 3; c < unknowns; ++c)
        if (ref.design_enu(r, c) != 0.0) group_column_[group_[r]] = c;
    // Sampling weights: inverse variance (C/N0 and elevation).
    for (int r = 0; r < rows_; ++r) {
      weight_.push_back(1.0 / (ref.sigmas(r) * ref.sigmas(r)));
      total_weight_ += weight_.back();
    }
    std::uint32_t groups = 0;
    for (int r = 0; r < rows_; ++r) groups |= 1u << group_[r];
    subset_size_ = 3 + std::popcount(groups) + 1;
  }

  /// Runs the search; returns the ENU offset of the best subset from `ref` and its inlier rows.
  Eigen::Vector3d run(RowMask& best_rows) {
    Eigen::Vector3d best_delta_enu = Eigen::Vector3d::Zero();
    double best_cost = cost_(ref_.residuals, ref_.sigmas, best_rows);
    ResidualVector trial_v(rows_);
    int trials = trials_needed(best_rows);
    for (int trial = 0; trial < trials && rows_ > 4; ++trial) {
      SubsetVector delta;
      if (!solve_subset(draw_subset(), delta)) continue;
      for (int r = 0; r < rows_; ++r) {
        double pred = 0.0;
        for (int a = 0; a < static_cast<int>(cols_.size()); ++a)
          pred += ref_.design_enu(r, cols_[a]) * delta(a);
        trial_v(r) = ref_.residuals(r) - pred;
      }
      RowMask inl;
      const double cost = cost_(trial_v, ref_.sigmas, inl);
      if (cost < best_cost) {
        best_cost = cost;
        best_delta_enu = delta.head<3>();
        best_rows = inl;
        trials = std::min(trials, std::max(trial + 1, trials_needed(best_rows)));
      }
    }
    return best_delta_enu;
  }

 private:
  // Adaptive trial count (RANSAC): enough subsets to draw an all-inlier one with probability
  // kAllInlierConfidence at the best inlier share seen so far, within [kMinTrials, trials].
  int trials_needed(const RowMask& inl) const {
    int k = 0;
    for (int r = 0; r < rows_; ++r) k += inl[r] ? 1 : 0;
    const double w = std::pow(static_cast<double>(k) / rows_, subset_size_);
    if (w >= 1.0) return kMinTrials;
    if (w <= 0.0) return o_.trials;
    return std::clamp(static_cast<int>(std::ceil(std::log(1.0 - kAllInlierConfidence) / std::log(1.0 - w))),
                      kMinTrials, o_.trials);
  }

  /// Draws a minimal-plus-one subset without replacement, weighted; returns the clock groups drawn.
  std::uint32_t draw_subset() {
    pick_.resize(static_cast<std::size_t>(rows_));
    for (auto& b : pick_) b = false;
    std::uint32_t groups = 0;
    count_ = 0;
    double remaining = total_weight_;
    while (remaining > 0.0 && count_ < 3 + std::popcount(groups) + 1) {
      double u = rng_.uniform() * remaining;
      int chosen = -1;
      for (int r = 0; r < rows_; ++r) {
        if (pick_[r]) continue;
        chosen = r;
        u -= weight_[r];
        if (u <= 0.0) break;
      }
      if (chosen < 0) break;
      pick_[chosen] = true;
      remaining -= weight_[chosen];
      groups |= 1u << group_[chosen];
      ++count_;
    }
    return groups;
  }

  /// One weighted Gauss-Newton step on the picked rows: position + the clocks of `groups`.
  bool solve_subset(std::uint32_t groups, SubsetVector& delta) {
    cols_.clear();
    for (int c = 0; c < 3; ++c) cols_.push_back(c);
    for (int g = 0; g < kSystemCount; ++g)
      if ((groups >> g) & 1u) cols_.push_back(group_column_[g]);
    const int m = static_cast<int>(cols_.size());
    if (count_ < m) return false;
    NormalMatrix nmat = NormalMatrix::Zero(m, m);
    SubsetVector rhs = SubsetVector::Zero(m);
    for (int r = 0; r < rows_; ++r) {
      if (!pick_[r]) continue;
      const double w = weight_[r];
      for (int a = 0; a < m; ++a) {
        const double ha = ref_.design_enu(r, cols_[a]);
        rhs(a) += w * ha * ref_.residuals(r);
        for (int b = 0; b < m; ++b) nmat(a, b) += w * ha * ref_.design_enu(r, cols_[b]);
      }
    }
    Eigen::LDLT<NormalMatrix> ldlt(nmat);
    if (ldlt.info() != Eigen::Success) return false;
    delta = ldlt.solve(rhs);
    return delta.allFinite() && !(delta.head<3>().norm() > kMaxSubsetStep_m);
  }

  const WlsSolution& ref_;
  const ConsensusOptions& o_;
  int rows_;
  StaticVector<int, kMaxSatsPerEpoch> group_;      // clock group of each row
  StaticVector<int, kMaxUnknowns> group_column_;   // design column of each clock group's clock, or -1
  StaticVector<double, kMaxSatsPerEpoch> weight_;  // sampling weight of each row
  double total_weight_ = 0.0;
  int subset_size_ = 0;
  ConsensusCost cost_;
  Xorshift64Star rng_;
  RowMask pick_;
  int count_ = 0;
  StaticVector<int, kMaxUnknowns> cols_;
};

}  // namespace

std::string ConsensusOptions::validate() const {
  if (trials < 1) return "consensus trials must be >= 1 (got " + std::to_string(trials) + ")";
  if (!(inlier_sigma > 0.0)) return "inlier_sigma must be > 0";
  return {};
}

ConsensusEstimator::ConsensusEstimator(ConsensusOptions options, WlsFdeOptions fde,
                                       std::shared_ptr<const IntegrityThresholds> thresholds)
    : options_(options), fde_(fde), thresholds_(std::move(thresholds)) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (const std::string e = fde_.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!thresholds_) throw std::invalid_argument("ConsensusEstimator needs integrity thresholds");
}

Estimate ConsensusEstimator::estimate(const EpochInput& in, Fix& fix) {
  const MeasurementSet& ms = in.measurements;
  const double tow = in.time.tow_s();
  const MeasurementMask all = all_measurements(ms.size());
  // The all-satellite solution gives elevations, atmosphere and sigmas for every measurement,
  // and the linearisation point of the search.
  const WlsSolution ref = solve_wls(ms, in.wls, tow, in.day_of_year, in.seed_m, &all);
  if (in.reference_models) *in.reference_models = ref.results;
  const SnapshotIntegrity rules{true, fde_.max_gdop};
  if (!ref.valid) {
    snapshot_fix(ms, in.time, ref, all, GlobalTest{}, rules, *thresholds_, fix);
    return Estimate{ref, false};
  }
  RowMask best_rows;
  const Eigen::Vector3d best_delta_enu = ConsensusSearch(ms, ref, options_, tow).run(best_rows);
  const Geodetic ref_geo = ecef_to_geodetic(ref.position_m);
  const Eigen::Vector3d best_p =
      ref.position_m + ecef_to_enu_rotation(ref_geo.lat_rad, ref_geo.lon_rad).transpose() * best_delta_enu;
  // Refine on the consensus set (all satellites if it has fewer than 4), then let FDE check it.
  MeasurementMask consensus = all;
  for (auto& b : consensus) b = false;
  int kept = 0;
  for (int r = 0; r < static_cast<int>(best_rows.size()); ++r) {
    consensus[ref.row_index[r]] = best_rows[r];
    kept += best_rows[r] ? 1 : 0;
  }
  if (kept < 4) consensus = all;
  const FdeResult r =
      solve_with_fde(ms, in.wls, tow, in.day_of_year, best_p, consensus, fde_.max_exclusions, *thresholds_);
  const bool refined = r.solution.valid;  // else: the all-satellite solution, as it is
  const WlsSolution& sol = refined ? r.solution : ref;
  snapshot_fix(ms, in.time, sol, refined ? r.kept : all, refined ? r.test : global_test(ref, *thresholds_),
               rules, *thresholds_, fix);
  return Estimate{sol, fix.has_position()};
}

}  // namespace urbantoll::gnss
