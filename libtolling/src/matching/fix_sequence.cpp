#include "tolling/matching/fix_sequence.hpp"

#include <Eigen/Geometry>
#include <sstream>

namespace urbantoll::matching {

std::string MatchSummary::to_string() const {
  std::ostringstream o;
  o << "epochs " << epochs << ", fixes " << fixes << ", matched " << matched << ", no candidate "
    << no_candidate << ", breaks " << breaks;
  return o.str();
}

MatchedFix match_onto(const map::RoadNetwork& network, const gnss::RoadCandidate& c,
                      const Eigen::Vector3d& fix_m) {
  const map::SegmentProjection p = network.project(c.key, fix_m);
  MatchedFix m;
  m.matched = true;
  m.key = c.key;
  m.along_m = p.along_m;
  m.lateral_m = p.lateral_m;
  m.distance_m = p.distance_m;
  const double f = c.length_m > 0.0 ? p.along_m / c.length_m : 0.0;
  m.point_m = c.start_m + f * (c.end_m - c.start_m);
  return m;
}

double horizontal_distance_m(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const Eigen::Vector3d up = a.normalized();
  return (d - d.dot(up) * up).norm();
}

}  // namespace urbantoll::matching
