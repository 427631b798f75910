// Street sections of a city (the Urban Trench model's W, H, P per stretch of road segment) and
// their GeoJSON file: LineStrings along the road with W, H, P and the segment id (docs/urban-trench.md).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "gnss/urban_trench/street_section.hpp"

namespace urbantoll::trench {

/// Where a section's numbers come from.
enum class SectionOrigin { Truth, Derived, Learned, Manual };
const char* to_string(SectionOrigin o);
SectionOrigin section_origin_from_string(const std::string& s);  // throws std::invalid_argument

/// One section: the model numbers (gnss::StreetSection, heights above the antenna) plus where it
/// lies (a polyline along the road segment, from -> to, in the file's local frame).
struct SectionRecord {
  std::string segment;                     // road segment id "<way>:<k>" (libtolling's map)
  std::vector<Eigen::Vector2d> line_en_m;  // >= 2 points, east/north metres in the set's frame
  gnss::StreetSection model;               // azimuth_rad from the line when the file gives none
  SectionOrigin origin = SectionOrigin::Manual;
  double antenna_height_m = 1.5;  // what was subtracted from the building heights
  int passes = 0;                 // learned sections: vehicle passes used (0 otherwise)
};

/// A city's sections in one local ENU frame (origin: the file's first coordinate unless given).
struct SectionSet {
  gnss::Geodetic origin;
  std::vector<SectionRecord> sections;  // model.index = position in this vector
};

struct SectionReadReport {
  std::int64_t features = 0;
  std::int64_t sections = 0;
  std::int64_t guessed_height = 0;  // sections whose height rests on a default
};

/// Reads a sections GeoJSON file (FeatureCollection of LineStrings, WGS-84). Throws
/// std::runtime_error naming the file, the feature number and what is wrong (missing W, negative
/// H, P outside [0, 1], fewer than 2 points, not JSON ...). `origin`: the local frame; null = the
/// first coordinate of the file at 0 m.
SectionSet read_sections_geojson(const std::string& path, const gnss::Geodetic* origin = nullptr,
                                 SectionReadReport* report = nullptr);
SectionSet parse_sections_geojson(const std::string& text, const gnss::Geodetic* origin = nullptr,
                                  SectionReadReport* report = nullptr);
/// Writes the set (the same schema; numbers in m, degrees at the edge).
std::string sections_to_geojson(const SectionSet& set);
void write_sections_geojson(const SectionSet& set, const std::string& path);

}  // namespace urbantoll::trench
