// The map's local frame: geodetic <-> local east/north metres via libgnss ECEF/ENU conversions.
#include "tolling/map/local_frame.hpp"

namespace urbantoll::map {

LocalFrame::LocalFrame(const gnss::Geodetic& origin)
    : origin_(origin), origin_ecef_(gnss::geodetic_to_ecef(origin)) {}

Eigen::Vector2d LocalFrame::to_en(double lat_rad, double lon_rad) const {
  const gnss::Geodetic g{lat_rad, lon_rad, origin_.height_m};
  const Eigen::Vector3d enu = gnss::ecef_to_enu(gnss::geodetic_to_ecef(g), origin_ecef_);
  return {enu.x(), enu.y()};
}

gnss::Geodetic LocalFrame::to_geodetic(const Eigen::Vector2d& en_m) const {
  return gnss::ecef_to_geodetic(gnss::enu_to_ecef(Eigen::Vector3d(en_m.x(), en_m.y(), 0.0), origin_ecef_));
}

}  // namespace urbantoll::map
