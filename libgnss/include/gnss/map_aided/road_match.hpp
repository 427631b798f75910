// What map-aided positioning says of one epoch: whether a road segment was chosen, which, where
// on it the fix lies, and the evidence (selection margin, candidates, residuals).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "gnss/map_aided/road_solution.hpp"

namespace urbantoll::gnss {

enum class RoadState : std::uint8_t {
  Off,          // no roads given
  NoPrior,      // nothing to look the road cache up around
  NoCandidate,  // no segment near the prior
  NoValid,      // candidates, none consistent (outside its segment, off its height, unsolvable)
  Matched,
};
const char* to_string(RoadState s);

/// What the stage did this epoch (Ceres-style summary).
struct RoadMatch {
  RoadState state = RoadState::Off;
  RoadMethod method = RoadMethod::UnknownElimination;
  std::uint32_t key = 0;   // the chosen segment (the source's number)
  double along_m = 0.0;    // of the fix, from the segment's from end
  double lateral_m = 0.0;  // of the fix, right of the centre line
  double margin = 0.0;     // best vs second best: residual-norm difference (Residual) or
                           // log-likelihood lead (Decoder); infinity with a single candidate
  int candidates = 0, valid = 0;
  bool connected = false;  // reachable from the previous epoch's segment
  double residual_norm = 0.0;
  double height_error_m = 0.0;
  int satellites = 0;          // pseudoranges in the chosen candidate's solution
  bool road_solution = false;  // the fix's position is that constrained solution (not a filter's)
};

/// The decoder's revised decision for an earlier epoch (fixed-lag smoothing): the segment it now
/// believes that epoch was on, and where (the candidate's constrained solution there).
struct RoadRevision {
  bool valid = false;
  double time_s = 0.0;  // that epoch's GPS time: week * 604800 + time of week
  std::uint32_t key = 0;
  double along_m = 0.0, lateral_m = 0.0;
  Eigen::Vector3d position_m{0, 0, 0};
};

}  // namespace urbantoll::gnss
