// The segment sequence decoded over time (beyond the paper, its stated next step): an online
// Viterbi over the candidate segments, emissions from each candidate's residuals, transitions
// from the network's route distances, one-way rules and speed (Newson & Krumm's form).
#pragma once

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
  /// The fastest a road vehicle moves: a route longer than max_speed * dt + slack is impossible.
  double max_speed_mps = 50.0;
  double route_slack_m = 30.0;  // candidates' along-road errors and the junction margins
  /// Emission: how far a candidate's solution may be from the prior (the filter's prediction,
  /// good to metres) before it costs; and the road height's spread.
  double prior_sigma_m = 10.0;
  double height_sigma_m = 5.0;
  /// A solution projecting past its segment's end is less likely on it (the junction margin lets
  /// it be a candidate): 2 m is a 1 s fix's along-road error.
  double outside_sigma_m = 2.0;
  /// More than this long without an epoch, the sequence restarts (the vehicle may be anywhere).
  double max_gap_s = 10.0;
  std::string validate() const;
};

/// One hypothesis: the vehicle on a segment, with the log-likelihood of the best sequence there.
struct SegmentHypothesis {
  std::uint32_t key = 0;
  RoadPosition position;
  Eigen::Vector3d position_m{0, 0, 0};  // ECEF of its solution
  double score = 0.0;                   // log-likelihood, the best hypothesis at 0
};

class SegmentDecoder {
 public:
  explicit SegmentDecoder(SegmentDecoderOptions options);  // throws std::invalid_argument

  /// Extends the sequences by one epoch of candidates (`valid` ones only take part); returns the
  /// index in `c` of the best hypothesis now (lag 0), or -1. `margin` gets its log-likelihood
  /// lead over the second best (infinity when alone).
  int step(double time_s, const CandidateSolutions& c, const RoadCandidates& roads, double* margin);
  void reset() { hypotheses_.clear(); }
  const StaticVector<SegmentHypothesis, kMaxRoadCandidates>& hypotheses() const { return hypotheses_; }
  /// Whether `key` is one of the current hypotheses' segments or reachable from the best one
  /// within `reach_m` (the paper's "connected to the previous segment").
  bool connected(std::uint32_t key, double along_m, const RoadCandidates& roads, double reach_m) const;

 private:
  double emission(const CandidateSolution& c) const;
  double transition(const SegmentHypothesis& from, const CandidateSolution& to, double dt,
                    const RoadCandidates& roads) const;

  SegmentDecoderOptions options_;
  StaticVector<SegmentHypothesis, kMaxRoadCandidates> hypotheses_;
  double last_time_s_ = 0.0;
};

}  // namespace urbantoll::gnss
