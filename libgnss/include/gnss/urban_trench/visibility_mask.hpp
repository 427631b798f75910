// The Urban Trench's per-satellite prediction: line of sight, or the number of specular wall
// reflections (<= 3) of the shortest path that reaches the antenna and its extra length (image method).
#pragma once

#include <cstdint>

#include "gnss/urban_trench/street_section.hpp"

namespace urbantoll::gnss {

enum class SignalClass : std::uint8_t {
  Los,      // the direct path clears the wall on the satellite's side
  Nlos,     // direct path blocked; a path of 1..3 wall reflections arrives
  Blocked,  // direct path blocked and no path of <= 3 reflections arrives
};
const char* to_string(SignalClass c);

constexpr int kMaxTrenchReflections = 3;

struct SignalPrediction {
  SignalClass signal_class = SignalClass::Los;
  int reflections = 0;             // of the shortest arriving path: 0 for Los, 1..3 for Nlos
  double extra_m = 0.0;            // its extra length over the direct path (0 for Los)
  bool multipath = false;          // Los, and a reflected copy arrives too
  double multipath_extra_m = 0.0;  // the shortest such copy's extra length
  /// The elevation above which the direct path clears the wall on the satellite's side (el_1);
  /// 0 when the street lies along the satellite's azimuth or that wall has no height.
  double critical_elevation_rad = 0.0;
};

/// Closed form of the image method in an infinite trench (docs/urban-trench.md, "The model"):
/// `lateral_p` is the antenna's P (0 = left facade, 1 = right, as driving from -> to), azimuth and
/// elevation the satellite's (radians). Elevations <= 0 are Blocked unless the street is open.
SignalPrediction predict_signal(const StreetSection& section, double lateral_p, double azimuth_rad,
                                double elevation_rad);

}  // namespace urbantoll::gnss
