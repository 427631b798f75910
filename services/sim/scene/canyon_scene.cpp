// The parametric street canyon: a straight two-way street of facade width W along an azimuth,
// rows of buildings of height H on both sides split into blocks with gaps, total length L.
#include <cmath>
#include <numbers>
#include <string>

#include "scene_kinds.hpp"
#include "scene_params.hpp"
#include "street_layout.hpp"
#include "tolling/map/topology.hpp"

namespace urbantoll::sim {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kSegmentTargetM = 50.0;
constexpr double kMinBuildingM = 2.0;  // a last block shorter than this is left out

}  // namespace

gnss::Geodetic default_scene_origin() { return {48.8566 * kDegToRad, 2.3522 * kDegToRad, 80.0}; }

map::CityMap make_canyon_scene(const std::vector<double>& p, const gnss::Geodetic* origin,
                               std::uint64_t /*seed*/, SceneStreets* streets) {
  const std::string name = "canyon";
  if (p.size() < 3) scene_error(name, "needs at least W,H,L (e.g. canyon:20,30,400)");
  const double width_m = p[0], height_m = p[1], length_m = p[2];
  const double azimuth_deg = p.size() > 3 ? p[3] : 90.0;
  const double block_m = p.size() > 4 ? p[4] : 40.0;
  const double gap_m = p.size() > 5 ? p[5] : 5.0;
  const double depth_m = p.size() > 6 ? p[6] : 15.0;
  if (!(width_m > 0.0 && width_m <= 200.0)) scene_error(name, "W must be in (0, 200] m");
  if (!(height_m > 0.0 && height_m <= 500.0)) scene_error(name, "H must be in (0, 500] m");
  if (!(length_m >= 10.0 && length_m <= 20000.0)) scene_error(name, "L must be in [10, 20000] m");
  if (!(block_m >= kMinBuildingM)) scene_error(name, "block_m must be at least 2 m");
  if (!(gap_m >= 0.0)) scene_error(name, "gap_m must not be negative");
  if (!(depth_m > 0.0)) scene_error(name, "depth_m must be positive");

  map::CityMap m;
  m.origin = origin != nullptr ? *origin : default_scene_origin();
  const double az = azimuth_deg * kDegToRad;

  // Centre line along the layout x axis from -L/2 to L/2, split into n pieces of ~50 m.
  const int n = std::max(1, static_cast<int>(std::lround(length_m / kSegmentTargetM)));
  const double piece_m = length_m / n;
  for (int k = 0; k <= n; ++k) m.nodes.push_back({0, layout_to_en(-0.5 * length_m + k * piece_m, 0.0, az)});
  const double carriageway_m = carriageway_width_m(width_m);
  for (int k = 0; k < n; ++k) {
    map::RoadSegment s;
    s.id = "canyon:" + std::to_string(k);
    s.index_in_way = k;
    s.from_node = static_cast<std::uint32_t>(k);
    s.to_node = static_cast<std::uint32_t>(k + 1);
    s.length_m = piece_m;
    s.width_m = carriageway_m;
    s.lanes = lanes_for(carriageway_m);
    s.highway = "scene";
    s.name = "canyon";
    m.segments.push_back(std::move(s));
  }

  // Blocks of block_m separated by gap_m, the same on both sides; facades exactly at y = +-W/2.
  std::int64_t id = 1;
  const double half = 0.5 * width_m;
  for (double u = -0.5 * length_m; u < 0.5 * length_m - kMinBuildingM; u += block_m + gap_m) {
    const double u1 = std::min(u + block_m, 0.5 * length_m);
    if (u1 - u < kMinBuildingM) break;
    m.buildings.push_back(rectangle_building(id++, u, half, u1, half + depth_m, height_m, az));
    m.buildings.push_back(rectangle_building(id++, u, -half - depth_m, u1, -half, height_m, az));
  }
  map::build_segments_at_node(m);
  if (streets != nullptr) streets->facade_width_m.assign(m.segments.size(), width_m);
  return m;
}

}  // namespace urbantoll::sim
