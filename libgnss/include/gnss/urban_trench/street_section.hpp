// The Urban Trench's street section (Bétaille, Peyret, Ortiz): an infinite straight street of width W
// between two building walls of heights H_left / H_right above the antenna, and where to find one.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace urbantoll::gnss {

/// One street section, in the frame of its road segment's from -> to direction ("left" and
/// "right" as seen driving from -> to). Heights are above the antenna (building height minus the
/// antenna's height above the road). Angles in radians.
struct StreetSection {
  double width_m = 0.0;         // W, facade to facade (> 0)
  double height_left_m = 0.0;   // H of the left wall above the antenna (0 = open side)
  double height_right_m = 0.0;  // H of the right wall
  double lateral_p = 0.5;       // P of a vehicle driving from -> to: 0 = left facade, 1 = right
  double lateral_min_p = 0.0;   // the carriageway's extent across the street, as fractions of W:
  double lateral_max_p = 1.0;   //   where lateral hypotheses may lie (sidewalks excluded)
  double azimuth_rad = 0.0;     // street direction from -> to, clockwise from north
  // One-sigma uncertainty of the model, for the trench protection level (and the weights).
  double width_sigma_m = 0.0;
  double height_sigma_m = 0.0;
  double lateral_sigma_p = 0.0;
  double azimuth_sigma_rad = 0.0;
  bool height_guessed = false;  // some wall height rests on a default, not on a tag or a survey
  std::uint32_t index = 0;      // the section's number in its source (for names and diagnostics)
};

/// The section a position falls in, and where in it.
struct SectionMatch {
  const StreetSection* section = nullptr;  // null: no section applies (open sky or off the map)
  double along_m = 0.0;                    // from the section's start, along from -> to
  double lateral_m = 0.0;                  // from the centre line, positive to the right
  double distance_m = 0.0;                 // from the position to the section's centre line
};

/// Where street sections come from (libtolling's section index, a test's fixed section). libgnss
/// knows no map storage: it asks this for the section at a position.
class StreetSectionSource {
 public:
  virtual ~StreetSectionSource() = default;
  /// The section that applies at an ECEF position (the prior: the previous fix), or none.
  /// Must be thread-compatible: const calls from many threads at once are allowed.
  virtual SectionMatch section_at(const Eigen::Vector3d& ecef_m) const = 0;
};

}  // namespace urbantoll::gnss
