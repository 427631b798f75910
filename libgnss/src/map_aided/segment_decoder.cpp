#include "gnss/map_aided/segment_decoder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace urbantoll::gnss {

std::string SegmentDecoderOptions::validate() const {
  if (!(transition_beta_m > 0.0)) return "decoder transition_beta_m must be > 0";
  if (!(switch_cost >= 0.0)) return "decoder switch_cost must be >= 0";
  if (!(max_speed_mps > 0.0) || !(route_slack_m >= 0.0))
    return "decoder max_speed_mps must be > 0 and route_slack_m >= 0";
  if (!(prior_sigma_m > 0.0) || !(height_sigma_m > 0.0) || !(outside_sigma_m > 0.0))
    return "decoder prior_sigma_m, height_sigma_m and outside_sigma_m must be > 0";
  if (!(max_gap_s > 0.0)) return "decoder max_gap_s must be > 0";
  if (!(backward_tolerance_m >= 0.0)) return "decoder backward_tolerance_m must be >= 0";
  if (lag_epochs < 0 || lag_epochs > kMaxDecoderLag)
    return "decoder lag_epochs must be 0.." + std::to_string(kMaxDecoderLag);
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
  const double straight = (to.solution.position_m - from.position_m).norm();
  double route = roads.route_distance_m(from.position, target, reach);
  // A slow or stopped vehicle's fixes jitter back and forth along the road: a step backwards no
  // longer than the fixes' noise is that noise, not a U-turn (nor a loop round the block on a
  // one-way street). Only asked when the forward route does not already fit.
  if (!(route <= straight + options_.backward_tolerance_m)) {
    const double back = roads.route_distance_m(target, from.position, options_.backward_tolerance_m);
    if (back < route) route = back;
  }
  if (!std::isfinite(route)) return -std::numeric_limits<double>::infinity();
  const double stay = from.key == to.plane.candidate.key ? 0.0 : options_.switch_cost;
  return -std::fabs(route - straight) / options_.transition_beta_m - stay;
}

SegmentDecoder::Frame& SegmentDecoder::push(double time_s) {
  newest_ = (newest_ + 1) % kHistory;
  frames_ = std::min(frames_ + 1, kHistory);
  Frame& f = history_[newest_];
  f.time_s = time_s;
  f.hypotheses.clear();
  f.back.clear();
  f.best = -1;
  return f;
}

void SegmentDecoder::skip(double time_s) { push(time_s); }

void SegmentDecoder::reset() { frames_ = 0; }

int SegmentDecoder::step(double time_s, const CandidateSolutions& c, const RoadCandidates& roads,
                         double* margin) {
  // The previous frame's hypotheses, unless too old to follow.
  const Frame* prev = frames_ > 0 ? &frame(0) : nullptr;
  if (prev && !(time_s - prev->time_s > 0.0 && time_s - prev->time_s <= options_.max_gap_s)) prev = nullptr;
  const double dt = prev ? time_s - prev->time_s : 0.0;
  Frame& f = push(time_s);
  StaticVector<int, kMaxRoadCandidates> index;  // candidate of each new hypothesis
  bool linked = false;
  for (int j = 0; j < static_cast<int>(c.size()); ++j) {
    if (!c[j].valid) continue;
    double best = -std::numeric_limits<double>::infinity();
    int from = -1;
    for (int i = 0; prev && i < static_cast<int>(prev->hypotheses.size()); ++i) {
      const double s = prev->hypotheses[i].score + transition(prev->hypotheses[i], c[j], dt, roads);
      if (s > best) {
        best = s;
        from = i;
      }
    }
    linked |= from >= 0;
    SegmentHypothesis h;
    h.key = c[j].plane.candidate.key;
    h.position = RoadPosition{h.key, c[j].solution.on_road.along_m};
    h.lateral_m = c[j].solution.on_road.lateral_m;
    h.position_m = c[j].solution.position_m;
    h.score = best + emission(c[j]);
    f.hypotheses.push_back(h);
    f.back.push_back(static_cast<std::int8_t>(from));
    index.push_back(j);
  }
  // No candidate reachable from any hypothesis: the sequence restarts on this epoch's evidence.
  if (!linked)
    for (std::size_t k = 0; k < f.hypotheses.size(); ++k) {
      f.hypotheses[k].score = emission(c[index[k]]);
      f.back[k] = -1;
    }
  int best = -1, second = -1;
  for (int k = 0; k < static_cast<int>(f.hypotheses.size()); ++k) {
    if (!std::isfinite(f.hypotheses[k].score)) continue;
    if (best < 0 || f.hypotheses[k].score > f.hypotheses[best].score) {
      second = best;
      best = k;
    } else if (second < 0 || f.hypotheses[k].score > f.hypotheses[second].score) {
      second = k;
    }
  }
  if (margin)
    *margin = best >= 0 && second >= 0 ? f.hypotheses[best].score - f.hypotheses[second].score
                                       : std::numeric_limits<double>::infinity();
  if (best < 0) {
    f.hypotheses.clear();
    f.back.clear();
    return -1;
  }
  // Scores relative to the best (it stays at 0: no drift to -infinity over a long drive); an
  // impossible hypothesis is dropped (its successors could not follow it anyway).
  const double top = f.hypotheses[best].score;
  for (SegmentHypothesis& h : f.hypotheses) h.score -= top;
  f.best = best;
  return index[best];
}

SegmentDecision SegmentDecoder::decided(int lag) const {
  SegmentDecision d;
  if (lag < 1 || lag > options_.lag_epochs || lag >= frames_) return d;
  int k = frame(0).best;
  for (int age = 0; age < lag; ++age) {
    const Frame& f = frame(age);
    // Broken here: the older part is traced from its own best.
    k = k >= 0 && f.back[k] >= 0 ? f.back[k] : frame(age + 1).best;
  }
  const Frame& target = frame(lag);
  d.time_s = target.time_s;
  if (k < 0 || k >= static_cast<int>(target.hypotheses.size())) return d;
  d.valid = true;
  d.hypothesis = target.hypotheses[k];
  return d;
}

}  // namespace urbantoll::gnss
