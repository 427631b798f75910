// A road segment as the map-aided solver sees it (Fouque & Bonnifait §3.2-3.3): a vertical plane
// through the segment's centre line, in a local tangent frame shared by one epoch's road cache.
#pragma once

#include <Eigen/Core>

#include "gnss/map_aided/road_candidates.hpp"

namespace urbantoll::gnss {

/// East-north-up frame at one point (the epoch's prior): every candidate of the epoch is solved
/// in it, so their solutions, residuals and distances compare directly.
struct LocalTangentFrame {
  Eigen::Vector3d origin_m{0, 0, 0};                     // ECEF
  Eigen::Matrix3d to_enu = Eigen::Matrix3d::Identity();  // ECEF -> ENU rotation at the origin
  static LocalTangentFrame at(const Eigen::Vector3d& ecef_m);
  Eigen::Vector3d enu(const Eigen::Vector3d& ecef_m) const { return to_enu * (ecef_m - origin_m); }
  Eigen::Vector3d ecef(const Eigen::Vector3d& enu_m) const { return origin_m + to_enu.transpose() * enu_m; }
  Eigen::Vector3d ecef_direction(const Eigen::Vector3d& enu_dir) const {
    return to_enu.transpose() * enu_dir;
  }
};

/// Where a point lies relative to a road plane.
struct RoadProjection {
  double along_m = 0.0;    // from the from end, along the centre line
  double lateral_m = 0.0;  // from the centre line, positive to the right of from -> to
  double up_m = 0.0;       // local up coordinate of the point
};

struct RoadPlane {
  RoadCandidate candidate;
  Eigen::Vector3d start_enu{0, 0, 0};  // centre line at the from end (up: the road surface)
  Eigen::Vector3d along{0, 1, 0};      // horizontal unit vector from -> to
  Eigen::Vector3d normal{1, 0, 0};     // horizontal unit vector to the right of from -> to
  double length_m = 0.0;
  double surface_rise_m = 0.0;  // road surface up at the to end minus at the from end

  /// Up coordinate of the road surface `along_m` from the from end (linear between the ends).
  double surface_up_m(double along_m) const;
  RoadProjection project(const Eigen::Vector3d& enu_m) const;
  /// The point `along_m` along the centre line, `lateral_m` to its right, at local up `up_m`.
  Eigen::Vector3d point(double along_m, double lateral_m, double up_m) const;
};

/// The candidate's plane in `frame`. A segment without horizontal length gets a north axis.
RoadPlane make_road_plane(const RoadCandidate& c, const LocalTangentFrame& frame);

}  // namespace urbantoll::gnss
