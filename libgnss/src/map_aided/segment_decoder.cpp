#include "gnss/map_aided/segment_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace urbantoll::gnss {

std::string SegmentDecoderOptions::validate() const {
  if (!(transition_beta_m > 0.0)) return "decoder transition_beta_m must be > 0";
  if (!(max_speed_mps > 0.0) || !(route_slack_m >= 0.0))
    return "decoder max_speed_mps must be > 0 and route_slack_m >= 0";
  if (!(prior_sigma_m > 0.0) || !(height_sigma_m > 0.0) || !(outside_sigma_m > 0.0))
    return "decoder prior_sigma_m, height_sigma_m and outside_sigma_m must be > 0";
  if (!(max_gap_s > 0.0)) return "decoder max_gap_s must be > 0";
  return {};
}

SegmentDecoder::SegmentDecoder(SegmentDecoderOptions options) : options_(options) {
  if (const std::string e = options_.validate(); !e.empty()) throw std::invalid_argument(e);
}

double SegmentDecoder::emission(const CandidateSolution& c) const {
  // Gaussian log-likelihood of the residuals; a satellite the candidate's trench dropped counts
  // as an average one (chi-square 1), so dropping is neither a reward nor a penalty.
  const double d = c.prior_distance_m / options_.prior_sigma_m;
  const double h = c.height_error_m / options_.height_sigma_m;
  const double o = c.outside_m / options_.outside_sigma_m;
  return -0.5 * (c.solution.weighted_sse + c.dropped + d * d + h * h + o * o);
}

double SegmentDecoder::transition(const SegmentHypothesis& from, const CandidateSolution& to, double dt,
                                  const RoadCandidates& roads) const {
  const double reach = options_.max_speed_mps * dt + options_.route_slack_m;
  const RoadPosition target{to.plane.candidate.key, to.solution.on_road.along_m};
  const double route = roads.route_distance_m(from.position, target, reach);
  if (!std::isfinite(route)) return -std::numeric_limits<double>::infinity();
  const Eigen::Vector3d d = to.solution.position_m - from.position_m;
  const double straight = d.norm();
  return -std::fabs(route - straight) / options_.transition_beta_m;
}

int SegmentDecoder::step(double time_s, const CandidateSolutions& c, const RoadCandidates& roads,
                         double* margin) {
  const double dt = time_s - last_time_s_;
  if (!hypotheses_.empty() && !(dt > 0.0 && dt <= options_.max_gap_s)) hypotheses_.clear();
  last_time_s_ = time_s;
  StaticVector<SegmentHypothesis, kMaxRoadCandidates> next;
  StaticVector<int, kMaxRoadCandidates> index;  // candidate of each new hypothesis
  bool linked = false;
  for (int j = 0; j < static_cast<int>(c.size()); ++j) {
    if (!c[j].valid) continue;
    double best = -std::numeric_limits<double>::infinity();
    for (const SegmentHypothesis& h : hypotheses_)
      best = std::max(best, h.score + transition(h, c[j], dt, roads));
    linked |= std::isfinite(best);
    SegmentHypothesis n;
    n.key = c[j].plane.candidate.key;
    n.position = RoadPosition{n.key, c[j].solution.on_road.along_m};
    n.position_m = c[j].solution.position_m;
    n.score = best + emission(c[j]);
    next.push_back(n);
    index.push_back(j);
  }
  // No candidate reachable from any hypothesis: the sequence restarts on this epoch's evidence.
  if (!linked)
    for (std::size_t k = 0; k < next.size(); ++k) next[k].score = emission(c[index[k]]);
  int best = -1, second = -1;
  for (int k = 0; k < static_cast<int>(next.size()); ++k) {
    if (!std::isfinite(next[k].score)) continue;
    if (best < 0 || next[k].score > next[best].score) {
      second = best;
      best = k;
    } else if (second < 0 || next[k].score > next[second].score) {
      second = k;
    }
  }
  if (margin)
    *margin = best >= 0 && second >= 0 ? next[best].score - next[second].score
                                       : std::numeric_limits<double>::infinity();
  hypotheses_.clear();
  if (best < 0) return -1;
  // Scores relative to the best (it stays at 0: no drift to -infinity over a long drive).
  const double top = next[best].score;
  for (SegmentHypothesis& h : next)
    if (std::isfinite(h.score)) {
      h.score -= top;
      hypotheses_.push_back(h);
    }
  return index[best];
}

bool SegmentDecoder::connected(std::uint32_t key, double along_m, const RoadCandidates& roads,
                               double reach_m) const {
  for (const SegmentHypothesis& h : hypotheses_) {
    if (h.key == key) return true;
    if (h.score == 0.0 &&
        std::isfinite(roads.route_distance_m(h.position, RoadPosition{key, along_m}, reach_m)))
      return true;
  }
  return false;
}

}  // namespace urbantoll::gnss
