// Builds a street layout: roads along every street split at junctions (shared nodes) and at
// most max_segment_m long, blocks between streets filled with rows of buildings with gaps.
#include "street_layout.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

#include "scene_rng.hpp"
#include "tolling/map/topology.hpp"

namespace urbantoll::sim {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
constexpr double kMinBuildingM = 3.0;  // shorter leftovers of a strip stay empty
constexpr double kMinBlockM = 4.0;     // narrower blocks stay empty

// Concatenation by append (GCC 12 flags operator+ on short literals with a false -Wrestrict).
std::string join(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (auto p : parts) out.append(p);
  return out;
}

struct Edge {
  double coord_m;
  double half_width_m;  // 0 at the layout's outer edge
};

class LayoutBuilder {
 public:
  LayoutBuilder(const StreetLayout& layout, std::uint64_t seed)
      : layout_(layout), az_(layout.x_axis_azimuth_deg * kDegToRad), rng_(seed) {}

  void roads(map::CityMap& m) {
    const double x_min =
        layout_.v_streets.front().position_m - 0.5 * layout_.v_streets.front().width_m - layout_.margin_m;
    const double x_max =
        layout_.v_streets.back().position_m + 0.5 * layout_.v_streets.back().width_m + layout_.margin_m;
    const double y_min =
        layout_.h_streets.front().position_m - 0.5 * layout_.h_streets.front().width_m - layout_.margin_m;
    const double y_max =
        layout_.h_streets.back().position_m + 0.5 * layout_.h_streets.back().width_m + layout_.margin_m;
    for (std::size_t j = 0; j < layout_.h_streets.size(); ++j) {
      std::vector<double> stations{x_min};
      for (const auto& v : layout_.v_streets) stations.push_back(v.position_m);
      stations.push_back(x_max);
      street(m, layout_.h_streets[j], join({"h", std::to_string(j)}), static_cast<std::int64_t>(j) + 1,
             stations, true, static_cast<int>(j));
    }
    for (std::size_t i = 0; i < layout_.v_streets.size(); ++i) {
      std::vector<double> stations{y_min};
      for (const auto& h : layout_.h_streets) stations.push_back(h.position_m);
      stations.push_back(y_max);
      street(m, layout_.v_streets[i], join({"v", std::to_string(i)}), static_cast<std::int64_t>(i) + 1001,
             stations, false, static_cast<int>(i));
    }
    map::build_segments_at_node(m);
    bounds_ = {x_min, x_max, y_min, y_max};
  }

  void buildings(map::CityMap& m) {
    std::vector<Edge> xs{{bounds_[0], 0.0}}, ys{{bounds_[2], 0.0}};
    for (const auto& v : layout_.v_streets) xs.push_back({v.position_m, 0.5 * v.width_m});
    for (const auto& h : layout_.h_streets) ys.push_back({h.position_m, 0.5 * h.width_m});
    xs.push_back({bounds_[1], 0.0});
    ys.push_back({bounds_[3], 0.0});
    for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
      for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
        block(m, xs[i].coord_m + xs[i].half_width_m, ys[j].coord_m + ys[j].half_width_m,
              xs[i + 1].coord_m - xs[i + 1].half_width_m, ys[j + 1].coord_m - ys[j + 1].half_width_m);
      }
    }
  }

  const std::vector<double>& facade_widths() const { return facade_widths_; }

 private:
  Eigen::Vector2d en(double along, double across, bool horizontal) const {
    return horizontal ? layout_to_en(along, across, az_) : layout_to_en(across, along, az_);
  }

  std::uint32_t junction(map::CityMap& m, int i, int j, const Eigen::Vector2d& p) {
    const auto [it, inserted] = junctions_.try_emplace({i, j}, static_cast<std::uint32_t>(m.nodes.size()));
    if (inserted) m.nodes.push_back({0, p});
    return it->second;
  }

  // One street: stations are the edge, every crossing street, the other edge.
  void street(map::CityMap& m, const LayoutStreet& s, const std::string& tag, std::int64_t way_id,
              const std::vector<double>& stations, bool horizontal, int index) {
    const double carriageway = carriageway_width_m(s.width_m);
    int k = 0;
    std::optional<std::uint32_t> prev;
    for (std::size_t st = 0; st + 1 < stations.size(); ++st) {
      const double a = stations[st], b = stations[st + 1];
      const int pieces = std::max(1, static_cast<int>(std::ceil((b - a) / layout_.max_segment_m - 1e-9)));
      // Oneway only between the outermost junctions: the stubs to the edge stay two-way.
      const bool oneway = s.oneway && st >= 1 && st + 2 < stations.size();
      for (int q = 0; q < pieces; ++q) {
        const double t0 = a + (b - a) * q / pieces, t1 = a + (b - a) * (q + 1) / pieces;
        std::uint32_t from = 0;
        if (prev) {
          from = *prev;
        } else {
          from = static_cast<std::uint32_t>(m.nodes.size());
          m.nodes.push_back({0, en(t0, s.position_m, horizontal)});
        }
        std::uint32_t to = 0;
        const bool at_station = q + 1 == pieces;
        if (at_station && st + 2 < stations.size()) {
          const int cross = static_cast<int>(st);  // crossing street index at station st + 1
          to = horizontal ? junction(m, cross, index, en(t1, s.position_m, true))
                          : junction(m, index, cross, en(t1, s.position_m, false));
        } else {
          to = static_cast<std::uint32_t>(m.nodes.size());
          m.nodes.push_back({0, en(t1, s.position_m, horizontal)});
        }
        map::RoadSegment seg;
        seg.id = join({layout_.prefix, ":", tag, ":", std::to_string(k)});
        seg.way_id = way_id;
        seg.index_in_way = k;
        seg.from_node = (oneway && s.reversed) ? to : from;
        seg.to_node = (oneway && s.reversed) ? from : to;
        seg.length_m = t1 - t0;
        seg.width_m = carriageway;
        seg.lanes = lanes_for(carriageway);
        seg.oneway = oneway;
        seg.highway = "scene";
        seg.name = s.name;
        m.segments.push_back(std::move(seg));
        facade_widths_.push_back(s.width_m);
        prev = to;
        ++k;
      }
    }
  }

  void block(map::CityMap& m, double x0, double y0, double x1, double y1) {
    const BlockStyle& st = layout_.style;
    const double bw = x1 - x0, bh = y1 - y0;
    if (bw < kMinBlockM || bh < kMinBlockM) return;
    const double d = rng_.uniform(st.depth_min_m, st.depth_max_m);
    if (bw < 2.0 * d + kMinBlockM || bh < 2.0 * d + kMinBlockM) {
      if (bw >= bh) {
        strip(m, true, x0, x1, y0, y1);
      } else {
        strip(m, false, y0, y1, x0, x1);
      }
      return;
    }
    strip(m, true, x0, x1, y0, y0 + d);           // south row
    strip(m, true, x0, x1, y1 - d, y1);           // north row
    strip(m, false, y0 + d, y1 - d, x0, x0 + d);  // west row
    strip(m, false, y0 + d, y1 - d, x1 - d, x1);  // east row
  }

  // Buildings along [a0, a1] (x when along_x), spanning [c0, c1] across, with random gaps.
  void strip(map::CityMap& m, bool along_x, double a0, double a1, double c0, double c1) {
    const BlockStyle& st = layout_.style;
    double pos = a0;
    while (a1 - pos >= kMinBuildingM) {
      double f = rng_.uniform(st.frontage_min_m, st.frontage_max_m);
      if (a1 - (pos + f) < 0.5 * st.frontage_min_m) f = a1 - pos;  // absorb a short leftover
      const double end = std::min(pos + f, a1);
      const double h = rng_.uniform(st.height_min_m, st.height_max_m);
      const std::int64_t id = static_cast<std::int64_t>(m.buildings.size()) + 1;
      m.buildings.push_back(along_x ? rectangle_building(id, pos, c0, end, c1, h, az_)
                                    : rectangle_building(id, c0, pos, c1, end, h, az_));
      pos = end;
      if (rng_.chance(st.gap_probability)) pos += rng_.uniform(st.gap_min_m, st.gap_max_m);
    }
  }

  const StreetLayout& layout_;
  double az_;
  std::vector<double> facade_widths_;  // per segment, in map order
  SceneRng rng_;
  std::map<std::pair<int, int>, std::uint32_t> junctions_;  // (v index, h index) -> node
  std::array<double, 4> bounds_{};
};

void check_streets(const std::vector<LayoutStreet>& streets, const char* which) {
  if (streets.empty()) throw std::invalid_argument(std::string("street layout: no ") + which + " street");
  for (std::size_t i = 0; i < streets.size(); ++i) {
    if (!(streets[i].width_m > 0.0)) throw std::invalid_argument("street layout: width must be positive");
    if (i > 0 && streets[i].position_m - streets[i - 1].position_m <
                     0.5 * (streets[i].width_m + streets[i - 1].width_m) + kMinBlockM) {
      throw std::invalid_argument(std::string("street layout: ") + which +
                                  " streets overlap or are unsorted");
    }
  }
}

}  // namespace

Eigen::Vector2d layout_to_en(double x_m, double y_m, double x_axis_azimuth_rad) {
  const double s = std::sin(x_axis_azimuth_rad), c = std::cos(x_axis_azimuth_rad);
  // x axis = (sin az, cos az) in (east, north); y axis = x axis turned 90 degrees to the left.
  return {x_m * s - y_m * c, x_m * c + y_m * s};
}

map::Building rectangle_building(std::int64_t id, double x0_m, double y0_m, double x1_m, double y1_m,
                                 double height_m, double x_axis_azimuth_rad) {
  map::Building b;
  b.id = id;
  b.height_m = height_m;
  b.height_source = map::HeightSource::Scene;
  b.footprint_en_m = {
      layout_to_en(x0_m, y0_m, x_axis_azimuth_rad), layout_to_en(x1_m, y0_m, x_axis_azimuth_rad),
      layout_to_en(x1_m, y1_m, x_axis_azimuth_rad), layout_to_en(x0_m, y1_m, x_axis_azimuth_rad)};
  return b;
}

double carriageway_width_m(double facade_width_m) {
  const double sidewalk = std::clamp(0.15 * facade_width_m, 1.5, 4.0);
  return std::max(2.5, facade_width_m - 2.0 * sidewalk);
}

int lanes_for(double carriageway_m) {
  return std::max(1, static_cast<int>(std::floor(carriageway_m / 3.25)));
}

map::CityMap build_street_layout(const StreetLayout& layout, const gnss::Geodetic& origin, std::uint64_t seed,
                                 SceneStreets* streets) {
  check_streets(layout.h_streets, "h");
  check_streets(layout.v_streets, "v");
  if (!(layout.max_segment_m > 1.0))
    throw std::invalid_argument("street layout: max_segment_m must exceed 1 m");
  map::CityMap m;
  m.origin = origin;
  LayoutBuilder builder(layout, seed);
  builder.roads(m);
  builder.buildings(m);
  if (streets != nullptr) streets->facade_width_m = builder.facade_widths();
  return m;
}

}  // namespace urbantoll::sim
