// A street layout: perpendicular streets (each with its own width and position) forming a
// network with junctions, city blocks between them filled with buildings along the facades.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gnss/frames/frames.hpp"
#include "sim/scene/scene.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

struct LayoutStreet {
  double position_m = 0.0;  // x of a "v" street, y of an "h" street, in the layout frame
  double width_m = 10.0;    // facade to facade
  std::string name;
  bool oneway = false;    // between its outermost junctions (the stubs to the edge stay two-way)
  bool reversed = false;  // oneway towards decreasing coordinate
};

/// How blocks are filled. Every draw is uniform in [min, max).
struct BlockStyle {
  double depth_min_m = 12.0, depth_max_m = 18.0;        // building depth from the facade line
  double frontage_min_m = 15.0, frontage_max_m = 30.0;  // building length along the street
  double gap_probability = 0.3;                         // chance of a gap after each building
  double gap_min_m = 3.0, gap_max_m = 8.0;
  double height_min_m = 15.0, height_max_m = 25.0;
};

struct StreetLayout {
  std::string prefix;                   // segment ids "<prefix>:h<j>:<k>" / "<prefix>:v<i>:<k>"
  std::vector<LayoutStreet> h_streets;  // along the layout x axis, sorted by y
  std::vector<LayoutStreet> v_streets;  // along the layout y axis, sorted by x
  double margin_m = 40.0;               // built band beyond the outermost streets
  double x_axis_azimuth_deg = 90.0;     // direction of the layout x axis (90 = east)
  double max_segment_m = 50.0;          // road segments are split to at most this length
  BlockStyle style;
};

/// Layout frame (x along x_axis_azimuth, y 90 degrees to its left) to east/north metres.
Eigen::Vector2d layout_to_en(double x_m, double y_m, double x_axis_azimuth_rad);
/// An axis-aligned rectangle of the layout frame as a building (counter-clockwise footprint).
map::Building rectangle_building(std::int64_t id, double x0_m, double y0_m, double x1_m, double y1_m,
                                 double height_m, double x_axis_azimuth_rad);

/// Carriageway width for a facade-to-facade width: minus two sidewalks of clamp(0.15 W, 1.5, 4) m.
double carriageway_width_m(double facade_width_m);
/// Lanes of 3.25 m that fit the carriageway (at least 1).
int lanes_for(double carriageway_m);

/// Roads (junctions shared, segments_at_node filled) and buildings of a layout; `streets`, when
/// not null, receives each segment's facade width (its street's width_m).
/// Throws std::invalid_argument when streets overlap or a width is not positive.
map::CityMap build_street_layout(const StreetLayout& layout, const gnss::Geodetic& origin, std::uint64_t seed,
                                 SceneStreets* streets = nullptr);

}  // namespace urbantoll::sim
