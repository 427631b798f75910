#include "gnss/urban_trench/visibility_mask.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::gnss {

const char* to_string(SignalClass c) {
  switch (c) {
    case SignalClass::Los:
      return "LOS";
    case SignalClass::Nlos:
      return "NLOS";
    case SignalClass::Blocked:
      return "BLOCKED";
  }
  return "?";
}

namespace {

/// The trench seen from one satellite: cross distances to the wall on the satellite's side
/// ("near") and to the other ("far"), their heights, and how fast a ray towards the satellite
/// climbs per metre of cross-street distance.
struct SideView {
  double near_m, far_m;      // antenna to the near / far wall, across the street
  double h_near_m, h_far_m;  // wall heights above the antenna
  double width_m;
  double climb;      // tan(el) / |sin(beta)|: height gained per metre across
  double cross_cos;  // cos(el) |sin(beta)|: extra path per metre of image offset
};

/// A path with k reflections, unfolded (image method): the backward ray from the antenna meets
/// the walls at cross distances d_1 < d_2 < ... ; for even k its first wall is the near one, for
/// odd k the far one; the walls alternate; after k reflections it must clear the near wall.
/// Returns the clearance distance d_{k+1}, or a negative value when a reflection point lies above
/// its wall (the ray escapes over it, away from the satellite).
double unfolded_clearance_m(const SideView& v, int k) {
  bool near = (k % 2 == 0);
  double d = near ? v.near_m : v.far_m;
  for (int bounce = 0; bounce < k; ++bounce) {
    const double wall_h = near ? v.h_near_m : v.h_far_m;
    if (!(d * v.climb < wall_h)) return -1.0;  // above this wall: no reflection there
    d += v.width_m;
    near = !near;
  }
  return d;  // the ray now meets the near wall (k reflections done)
}

}  // namespace

SignalPrediction predict_signal(const StreetSection& s, double lateral_p, double azimuth_rad,
                                double elevation_rad) {
  SignalPrediction out;
  const double sin_beta = std::sin(azimuth_rad - s.azimuth_rad);
  const bool left = sin_beta < 0.0;  // the satellite's side of the street
  const double p = std::clamp(lateral_p, 0.0, 1.0);
  SideView v{};
  v.width_m = s.width_m;
  v.near_m = (left ? p : 1.0 - p) * s.width_m;
  v.far_m = s.width_m - v.near_m;
  v.h_near_m = left ? s.height_left_m : s.height_right_m;
  v.h_far_m = left ? s.height_right_m : s.height_left_m;
  const double abs_sin = std::abs(sin_beta);
  if (v.h_near_m <= 0.0 || abs_sin == 0.0) return out;  // nothing between the antenna and the sky
  if (!(elevation_rad > 0.0)) {
    out.signal_class = SignalClass::Blocked;
    return out;
  }
  v.climb = std::tan(elevation_rad) / abs_sin;
  v.cross_cos = std::cos(elevation_rad) * abs_sin;
  out.critical_elevation_rad = std::atan(v.h_near_m * abs_sin / v.near_m);
  // Direct path: it climbs near_m * climb by the near wall.
  const bool los = v.near_m * v.climb >= v.h_near_m;
  out.signal_class = los ? SignalClass::Los : SignalClass::Blocked;
  for (int k = 1; k <= kMaxTrenchReflections; ++k) {
    const double d = unfolded_clearance_m(v, k);
    if (d < 0.0 || d * v.climb < v.h_near_m) continue;  // escapes, or still under the near wall
    // The final image lies (d - near) metres further from the satellite, across the street.
    const double extra = (d - v.near_m) * v.cross_cos;
    if (los) {
      out.multipath = true;
      out.multipath_extra_m = extra;
    } else {
      out.signal_class = SignalClass::Nlos;
      out.reflections = k;
      out.extra_m = extra;
    }
    return out;
  }
  return out;
}

}  // namespace urbantoll::gnss
