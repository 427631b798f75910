// Shared fixtures of the charging tests: hand-built road maps (a straight road, a grid with one-way
// streets), zones as polygons clipped by brute force (every edge intersection, midpoints tested),
// and fixes on the network.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "tolling/charging/charge_fix.hpp"
#include "tolling/map/city_map.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/map/topology.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::test {

inline constexpr double kDegRad = std::numbers::pi / 180.0;
inline constexpr std::int64_t kSecond_ns = 1'000'000'000;

inline map::RoadSegment road(const map::CityMap& m, const std::string& id, std::uint32_t a, std::uint32_t b,
                             bool oneway = false) {
  map::RoadSegment s;
  s.id = id;
  s.from_node = a;
  s.to_node = b;
  s.oneway = oneway;
  s.length_m = (m.nodes[b].en_m - m.nodes[a].en_m).norm();
  s.width_m = 7.0;
  s.highway = "primary";
  return s;
}

/// A straight road east along north = 0 from east = 0 to east = n x step_m, n segments "line:<k>".
inline map::CityMap straight_road(int n, double step_m) {
  map::CityMap m;
  m.origin = {51.5 * kDegRad, -0.1 * kDegRad, 45.0};
  for (int i = 0; i <= n; ++i) m.nodes.push_back({0, {i * step_m, 0.0}});
  for (int i = 0; i < n; ++i)
    m.segments.push_back(road(m, "line:" + std::to_string(i), static_cast<std::uint32_t>(i),
                              static_cast<std::uint32_t>(i + 1)));
  map::build_segments_at_node(m);
  return m;
}

/// A one-way square loop of side `side_m` (a roundabout): "ring:0".."ring:3", east, north, west,
/// south from (0, 0).
inline map::CityMap one_way_ring(double side_m) {
  map::CityMap m;
  m.origin = {51.5 * kDegRad, -0.1 * kDegRad, 45.0};
  for (const auto& p : {Eigen::Vector2d(0, 0), Eigen::Vector2d(side_m, 0), Eigen::Vector2d(side_m, side_m),
                        Eigen::Vector2d(0, side_m)})
    m.nodes.push_back({0, p});
  for (std::uint32_t k = 0; k < 4; ++k)
    m.segments.push_back(road(m, "ring:" + std::to_string(k), k, (k + 1) % 4, true));
  map::build_segments_at_node(m);
  return m;
}

/// An n x n grid of nodes `step_m` apart (node i*n+j at east i*step, north j*step); streets
/// "h:<j>:<i>" east from (i, j) and "v:<i>:<j>" north from (i, j); the ids in `oneway` are one-way.
inline map::CityMap grid_map(int n, double step_m, const std::vector<std::string>& oneway = {}) {
  map::CityMap m;
  m.origin = {51.5 * kDegRad, -0.1 * kDegRad, 45.0};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) m.nodes.push_back({0, {i * step_m, j * step_m}});
  const auto node = [&](int i, int j) { return static_cast<std::uint32_t>(i * n + j); };
  const auto one = [&](const std::string& id) {
    return std::find(oneway.begin(), oneway.end(), id) != oneway.end();
  };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      if (i + 1 < n) {
        const std::string id = "h:" + std::to_string(j) + ":" + std::to_string(i);
        m.segments.push_back(road(m, id, node(i, j), node(i + 1, j), one(id)));
      }
      if (j + 1 < n) {
        const std::string id = "v:" + std::to_string(i) + ":" + std::to_string(j);
        m.segments.push_back(road(m, id, node(i, j), node(i, j + 1), one(id)));
      }
    }
  }
  map::build_segments_at_node(m);
  return m;
}

/// Polygons (outer rings only, east/north m, not closed) clipped by brute force.
class PolygonZones : public zones::PlanarZones {
 public:
  explicit PolygonZones(std::vector<std::vector<Eigen::Vector2d>> polygons)
      : polygons_(std::move(polygons)) {}
  /// An axis-aligned square zone [e0, e1] x [n0, n1].
  static std::vector<Eigen::Vector2d> box(double e0, double n0, double e1, double n1) {
    return {{e0, n0}, {e1, n0}, {e1, n1}, {e0, n1}};
  }
  std::size_t size() const override { return polygons_.size(); }

  void clip(std::span<const Eigen::Vector2d> line, std::vector<zones::ZoneInterval>& out) const override {
    std::vector<zones::ZoneInterval> found;
    double base_m = 0.0;
    for (std::size_t k = 0; k + 1 < line.size(); ++k) {
      const Eigen::Vector2d a = line[k], b = line[k + 1];
      const double len = (b - a).norm();
      for (std::uint32_t z = 0; z < polygons_.size(); ++z) {
        std::vector<double> cuts{0.0, 1.0};
        const auto& poly = polygons_[z];
        for (std::size_t e = 0; e < poly.size(); ++e) {
          const Eigen::Vector2d p = poly[e], q = poly[(e + 1) % poly.size()];
          const Eigen::Vector2d r = b - a, s = q - p;
          const double den = r.x() * s.y() - r.y() * s.x();
          if (std::abs(den) < 1e-15) continue;
          const Eigen::Vector2d w = p - a;
          const double t = (w.x() * s.y() - w.y() * s.x()) / den, u = (w.x() * r.y() - w.y() * r.x()) / den;
          if (t > 0.0 && t < 1.0 && u >= 0.0 && u <= 1.0) cuts.push_back(t);
        }
        std::sort(cuts.begin(), cuts.end());
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
          if (!(cuts[c + 1] > cuts[c]) || !contains(z, a + (b - a) * (0.5 * (cuts[c] + cuts[c + 1]))))
            continue;
          const double f = base_m + cuts[c] * len, t = base_m + cuts[c + 1] * len;
          if (!found.empty() && found.back().zone == z && std::abs(found.back().to_m - f) < 1e-9)
            found.back().to_m = t;
          else
            found.push_back({z, f, t});
        }
      }
      base_m += len;
    }
    std::sort(found.begin(), found.end(), [](const auto& x, const auto& y) {
      return x.from_m < y.from_m || (x.from_m == y.from_m && x.zone < y.zone);
    });
    out.insert(out.end(), found.begin(), found.end());
  }

  bool contains(std::uint32_t zone, const Eigen::Vector2d& p) const override {
    const auto& poly = polygons_.at(zone);
    bool inside = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
      if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
          p.x() <
              (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
        inside = !inside;
    }
    return inside;
  }
  std::vector<std::vector<Eigen::Vector2d>> rings(std::uint32_t zone) const override {
    return {polygons_.at(zone)};
  }

 private:
  std::vector<std::vector<Eigen::Vector2d>> polygons_;
};

/// Sets the fix's latitude and longitude to the map point `en_m` (the route decoder reads those).
inline void place_fix(const map::RoadNetwork& net, const Eigen::Vector2d& en_m, charging::ChargeFix& f) {
  const gnss::Geodetic g = map::LocalFrame(net.map().origin).to_geodetic(en_m);
  f.lat_deg = g.lat_rad / kDegRad;
  f.lon_deg = g.lon_rad / kDegRad;
}

/// A good fix (HPL 5 m, 9 satellites) matched to segment `id` at along_m, its position on the
/// segment's centre line plus `lateral_m` to the right of from -> to.
inline charging::ChargeFix fix_on(const map::RoadNetwork& net, const std::string& id, double along_m,
                                  std::int64_t time_ns, double lateral_m = 0.0) {
  charging::ChargeFix f;
  f.time_ns = time_ns;
  f.valid = true;
  f.segment = net.key_of(id);
  f.along_m = along_m;
  f.hpl_m = 5.0;
  f.nsat = 9;
  f.road_margin = 10.0;
  if (f.segment) {
    const std::uint32_t k = *f.segment;
    const Eigen::Vector2d a = net.point_en(k, 0.0), b = net.point_en(k, net.segment_length_m(k));
    const Eigen::Vector2d u = (b - a).normalized();
    place_fix(net, net.point_en(k, along_m) + lateral_m * Eigen::Vector2d(u.y(), -u.x()), f);
  }
  return f;
}

/// The same with the tracking filter's horizontal velocity (east, north) [m/s].
inline charging::ChargeFix moving_fix_on(const map::RoadNetwork& net, const std::string& id, double along_m,
                                         std::int64_t time_ns, const Eigen::Vector2d& velocity_en_mps,
                                         double lateral_m = 0.0) {
  charging::ChargeFix f = fix_on(net, id, along_m, time_ns, lateral_m);
  f.vel_e_mps = velocity_en_mps.x();
  f.vel_n_mps = velocity_en_mps.y();
  f.speed_mps = velocity_en_mps.norm();
  return f;
}

/// A fix with a position but no segment.
inline charging::ChargeFix unmatched_fix(std::int64_t time_ns) {
  charging::ChargeFix f;
  f.time_ns = time_ns;
  f.valid = true;
  f.hpl_m = 5.0;
  f.nsat = 9;
  return f;
}

}  // namespace urbantoll::test
