#include "gnss/map_aided/road_plane.hpp"

#include <cmath>

#include "gnss/frames/frames.hpp"

namespace urbantoll::gnss {

LocalTangentFrame LocalTangentFrame::at(const Eigen::Vector3d& ecef_m) {
  LocalTangentFrame f;
  f.origin_m = ecef_m;
  const Geodetic g = ecef_to_geodetic(ecef_m);
  f.to_enu = ecef_to_enu_rotation(g.lat_rad, g.lon_rad);
  return f;
}

double RoadPlane::surface_up_m(double along_m) const {
  const double t = length_m > 0.0 ? along_m / length_m : 0.0;
  return start_enu.z() + t * surface_rise_m;
}

RoadProjection RoadPlane::project(const Eigen::Vector3d& enu_m) const {
  const Eigen::Vector3d d = enu_m - start_enu;
  return RoadProjection{d.dot(along), d.dot(normal), enu_m.z()};
}

Eigen::Vector3d RoadPlane::point(double along_m, double lateral_m, double up_m) const {
  Eigen::Vector3d p = start_enu + along_m * along + lateral_m * normal;
  p.z() = up_m;
  return p;
}

RoadPlane make_road_plane(const RoadCandidate& c, const LocalTangentFrame& frame) {
  RoadPlane p;
  p.candidate = c;
  p.start_enu = frame.enu(c.start_m);
  const Eigen::Vector3d end = frame.enu(c.end_m);
  Eigen::Vector3d d = end - p.start_enu;
  p.surface_rise_m = d.z();
  d.z() = 0.0;
  p.length_m = d.norm();
  // A degenerate segment (both ends at one place) still gets a frame: north, east to its right.
  p.along = p.length_m > 1e-6 ? Eigen::Vector3d(d / p.length_m) : Eigen::Vector3d(0, 1, 0);
  p.normal = Eigen::Vector3d(p.along.y(), -p.along.x(), 0.0);
  return p;
}

}  // namespace urbantoll::gnss
