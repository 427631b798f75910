// Street sections derived from the map's buildings: perpendicular profiles cast left and right from
// each road segment's centre line to the first facade, robust statistics per run of profiles, runs
// of homogeneous width and heights -> sections (W, H_left, H_right, P). docs/urban-trench.md,
// "Where the sections come from".
#pragma once

#include <cstdint>
#include <string>

#include "tolling/map/city_map.hpp"
#include "tolling/trench/street_sections.hpp"

namespace urbantoll::trench {

/// Which side of the carriageway traffic keeps to.
enum class DrivingSide { Right, Left };

/// Every default carries its reason in section_derive.cpp (kept there next to the method).
struct DeriveOptions {
  double profile_spacing_m = 5.0;       // between profiles along a segment
  int min_profiles_per_segment = 3;     // a shorter segment gets profiles closer together
  double max_facade_distance_m = 40.0;  // from the centre line; no facade within it = open side
  double antenna_height_m = 1.5;        // subtracted from the building heights
  double min_section_length_m = 20.0;   // a split never leaves a section shorter than this
  double width_change_m = 4.0;          // split where the median W changes by more than this ...
  double height_change_m = 4.0;         // ... or a side's median height by more than this
  double open_side_fraction = 0.5;      // a side is open when more of its profiles than this hit nothing
  double min_segment_length_m = 1.0;    // shorter segments get no section (counted)
  DrivingSide driving_side = DrivingSide::Right;
  double lane_width_m = 3.25;           // carriageway = lanes x this when a segment has no width
  double default_lateral_p = 0.5;       // P when a segment has neither width nor lanes
  double guessed_height_sigma_m = 5.0;  // H_sigma floor of a section resting on a default height
  bool keep_open_sections = false;      // also write sections with no facade on either side
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// What derive_sections cast, found and made.
struct DeriveSummary {
  std::int64_t segments = 0;                  // road segments of the map
  std::int64_t segments_skipped_short = 0;    // shorter than min_segment_length_m: no profile
  std::int64_t segments_without_section = 0;  // open on both sides (or no usable profile)
  std::int64_t segments_split = 0;            // segments giving two or more sections
  std::int64_t sections = 0;
  std::int64_t sections_open_skipped = 0;  // no facade on either side (unless keep_open_sections)
  std::int64_t sections_open_left = 0, sections_open_right = 0;  // one side open (H = 0 there)
  std::int64_t sections_height_guessed = 0;   // a building used rests on the city default height
  std::int64_t sections_no_lane_info = 0;     // P = default_lateral_p
  std::int64_t profiles = 0;                  // profile stations (each casts a left and a right ray)
  std::int64_t profiles_inside_building = 0;  // station inside a footprint: not used
  std::int64_t profiles_open_left = 0, profiles_open_right = 0;  // no facade within reach
  double width_median_m = 0.0;   // W over the sections written with facades on both sides (0: none)
  double height_median_m = 0.0;  // H over the closed sides of the sections written (0: none)
  std::string to_string() const;
};

/// Sections of every road segment of the map (in the map's frame: SectionSet::origin = map.origin),
/// origin Derived, segment by segment in map order, sections along each segment from -> to.
/// Throws std::invalid_argument with validate()'s message for invalid options.
SectionSet derive_sections(const map::CityMap& map, const DeriveOptions& options = {},
                           DeriveSummary* summary = nullptr);

}  // namespace urbantoll::trench
