// The map's local frame: WGS-84 longitude/latitude (radians) <-> east/north metres around a
// CityMap origin, through libgnss's ECEF and ENU conversions.
#pragma once

#include <Eigen/Core>

#include "gnss/frames/frames.hpp"

namespace urbantoll::map {

class LocalFrame {
 public:
  explicit LocalFrame(const gnss::Geodetic& origin);
  /// East/north metres of a point at the origin's ellipsoidal height.
  Eigen::Vector2d to_en(double lat_rad, double lon_rad) const;
  /// Geodetic position of an east/north point on the local plane (up = 0).
  gnss::Geodetic to_geodetic(const Eigen::Vector2d& en_m) const;
  const gnss::Geodetic& origin() const { return origin_; }

 private:
  gnss::Geodetic origin_;
  gnss::Ecef origin_ecef_;
};

}  // namespace urbantoll::map
