// The segment sequence decoded over time (beyond the paper, its stated next step): an online
// Viterbi over the candidate segments, emissions from each candidate's residuals, transitions
// from the network's route distances, one-way rules and speed (Newson & Krumm's form).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "gnss/core/static_vector.hpp"
#include "gnss/map_aided/road_candidates.hpp"
#include "gnss/map_aided/road_selection.hpp"

namespace urbantoll::gnss {

struct SegmentDecoderOptions {
  /// Transition: the route distance between consecutive solutions should equal their straight
  /// distance; their difference costs |d_route - d_straight| / beta (Newson & Krumm 2009: beta of
  /// a few metres for 1 Hz urban fixes; 5 m: a 1 s fix's error along the road).
  double transition_beta_m = 5.0;
  /// Changing segment costs this much log-likelihood beyond the route term: at a junction, or
  /// for a stopped vehicle, every segment meeting there fits the fixes about as well, and a
  /// sequence flipping between them each epoch is less likely than one that stays (one epoch's
  /// clear evidence overcomes it).
  double switch_cost = 1.0;
  /// The fastest a road vehicle moves: a route longer than max_speed * dt + slack is impossible.
  double max_speed_mps = 50.0;
  double route_slack_m = 30.0;  // candidates' along-road errors and the junction margins
  /// Emission: how far this epoch's own fix (the prior) is from the candidate's lane line: 1.5 m,
  /// the horizontal error of a filtered urban fix (docs/results/map-matching.md: 3 m and 10 m
  /// matched fewer segments); and the road height's spread.
  double prior_sigma_m = 1.5;
  double height_sigma_m = 5.0;
  /// A solution projecting past its segment's end is less likely on it (the junction margin lets
  /// it be a candidate): 2 m is a 1 s fix's along-road error.
  double outside_sigma_m = 2.0;
  /// More than this long without an epoch, the sequence restarts (the vehicle may be anywhere).
  double max_gap_s = 10.0;
  /// Consecutive solutions this far backwards along the road are noise (a stopped vehicle's
  /// fixes wander by metres), even on a one-way street: 5 m, a few sigmas of a filtered fix.
  double backward_tolerance_m = 5.0;
  /// Fixed-lag smoothing: decided(lag) traces the best sequence back this many epochs at most. A
  /// vehicle passing a junction is on either segment within a fix's error of it; a few epochs
  /// later the road it took says which (0: online decisions only).
  int lag_epochs = 5;
  std::string validate() const;
};

/// Longest decoding lag: each epoch of lag keeps one frame of hypotheses per vehicle (~0.8 kB).
inline constexpr int kMaxDecoderLag = 10;

/// One hypothesis: the vehicle on a segment, with the log-likelihood of the best sequence there.
struct SegmentHypothesis {
  std::uint32_t key = 0;
  RoadPosition position;
  double lateral_m = 0.0;               // of its solution, right of the centre line
  Eigen::Vector3d position_m{0, 0, 0};  // ECEF of its solution
  double score = 0.0;                   // log-likelihood, the best hypothesis at 0
};

/// The decision for an earlier epoch, revised with the epochs that followed it.
struct SegmentDecision {
  bool valid = false;  // false: that epoch had no hypothesis (or is older than the history)
  double time_s = 0.0;
  SegmentHypothesis hypothesis;
};

class SegmentDecoder {
 public:
  explicit SegmentDecoder(SegmentDecoderOptions options);  // throws std::invalid_argument

  /// Extends the sequences by one epoch of candidates (`valid` ones only take part); returns the
  /// index in `c` of the best hypothesis now (lag 0), or -1. `margin` gets its log-likelihood
  /// lead over the second best (infinity when alone).
  int step(double time_s, const CandidateSolutions& c, const RoadCandidates& roads, double* margin);
  /// An epoch without candidates: the sequence breaks there (the history keeps an empty frame).
  void skip(double time_s);
  void reset();
  const StaticVector<SegmentHypothesis, kMaxRoadCandidates>& hypotheses() const {
    return frame(0).hypotheses;
  }
  /// The best sequence ending now, traced back `lag` epochs (1..options.lag_epochs): the fixed-lag
  /// smoothed segment of that epoch. Where the sequence restarted in between, the earlier part's
  /// own best sequence is traced.
  SegmentDecision decided(int lag) const;

 private:
  struct Frame {
    double time_s = 0.0;
    StaticVector<SegmentHypothesis, kMaxRoadCandidates> hypotheses;
    StaticVector<std::int8_t, kMaxRoadCandidates> back;  // predecessor in the previous frame, -1 = none
    int best = -1;
  };
  double emission(const CandidateSolution& c) const;
  double transition(const SegmentHypothesis& from, const CandidateSolution& to, double dt,
                    const RoadCandidates& roads) const;
  const Frame& frame(int age) const { return history_[(newest_ - age + kHistory) % kHistory]; }
  Frame& push(double time_s);

  static constexpr int kHistory = kMaxDecoderLag + 1;
  SegmentDecoderOptions options_;
  std::array<Frame, kHistory> history_{};
  int newest_ = 0, frames_ = 0;
};

}  // namespace urbantoll::gnss
