// True street sections of a scene: the buildings facing each segment found through an R-tree of
// their bounding boxes and an exact facade-line test (scene facades lie exactly W/2 from the centre
// line), the segment cut into pieces of constant facing on both sides, pieces grouped into
// sections, the lane model's P.
#include "sim/scene/true_sections.hpp"

// Boost 1.74's math constants (pulled in by Boost.Geometry) include a header it itself deprecates.
#define BOOST_ALLOW_DEPRECATED_HEADERS

#include <algorithm>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace urbantoll::sim {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BgPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BgBox = bg::model::box<BgPoint>;
using TreeValue = std::pair<BgBox, std::uint32_t>;  // a building's bounding box, its index
using Tree = bgi::rtree<TreeValue, bgi::rstar<16>>;

constexpr double kOnLineM = 1e-6;    // a footprint edge this close to a facade line lies on it
constexpr double kMinPieceM = 1e-9;  // shorter pieces between breakpoints are dropped

// A stretch of facade along the segment (along metres from its from node), with its height.
struct Facade {
  double from_m, to_m, height_m;
};

// A piece of the segment with the same facing on both sides; NaN height = nothing faces that side.
struct Piece {
  double from_m, to_m;
  double height_m[2];  // [0] left, [1] right
};

bool built(double h) { return !std::isnan(h); }

// Length-weighted mean and squared deviations of one side's built heights over pieces [first, end).
struct SideStats {
  double mean_m = 0.0;  // 0 when nothing is built
  double built_m = 0.0;
  double sum_sq_m3 = 0.0;  // sum of length x (height - mean)^2
};

SideStats side_stats(const std::vector<Piece>& pieces, std::size_t first, std::size_t end, int side) {
  SideStats s;
  double ref = std::numeric_limits<double>::quiet_NaN(), sum_dev = 0.0;
  for (std::size_t k = first; k < end; ++k) {
    const double h = pieces[k].height_m[side];
    if (!built(h)) continue;
    if (std::isnan(ref)) ref = h;  // offsets from the first height: equal heights give it exactly
    const double len = pieces[k].to_m - pieces[k].from_m;
    s.built_m += len;
    sum_dev += len * (h - ref);
  }
  if (s.built_m <= 0.0) return s;
  s.mean_m = ref + sum_dev / s.built_m;
  for (std::size_t k = first; k < end; ++k) {
    const double h = pieces[k].height_m[side];
    if (built(h)) s.sum_sq_m3 += (pieces[k].to_m - pieces[k].from_m) * (h - s.mean_m) * (h - s.mean_m);
  }
  return s;
}

class SectionBuilder {
 public:
  SectionBuilder(const map::CityMap& m, const TrafficOptions& traffic, const TrueSectionOptions& options)
      : map_(m), traffic_(traffic), options_(options) {
    std::vector<TreeValue> boxes;
    boxes.reserve(m.buildings.size());
    for (std::size_t i = 0; i < m.buildings.size(); ++i) {
      const auto& f = m.buildings[i].footprint_en_m;
      if (f.empty()) continue;
      Eigen::Vector2d lo = f.front(), hi = f.front();
      for (const auto& p : f) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      boxes.emplace_back(BgBox(BgPoint(lo.x(), lo.y()), BgPoint(hi.x(), hi.y())),
                         static_cast<std::uint32_t>(i));
    }
    tree_ = Tree(boxes.begin(), boxes.end());
  }

  void segment(std::size_t index, double facade_width_m, trench::SectionSet& out) const {
    const map::RoadSegment& seg = map_.segments[index];
    const Eigen::Vector2d a = map_.nodes.at(seg.from_node).en_m, b = map_.nodes.at(seg.to_node).en_m;
    const double length = (b - a).norm();
    if (!(length > 0.0)) throw std::invalid_argument("true sections: segment '" + seg.id + "' has no length");
    const Eigen::Vector2d dir = (b - a) / length;
    const double half = 0.5 * facade_width_m;

    // The facades on each side, clipped to the segment.
    std::vector<Facade> sides[2];
    const double reach = half + 1.0;
    const BgBox query(BgPoint(std::min(a.x(), b.x()) - reach, std::min(a.y(), b.y()) - reach),
                      BgPoint(std::max(a.x(), b.x()) + reach, std::max(a.y(), b.y()) + reach));
    const auto visit = [&](const TreeValue& v) {
      const map::Building& bld = map_.buildings[v.second];
      facing(bld, a, dir, length, half, sides);
    };
    tree_.query(bgi::intersects(query), boost::make_function_output_iterator(visit));

    // Pieces between every facade end on either side.
    std::vector<double> cuts{0.0, length};
    for (const auto& side : sides) {
      for (const Facade& f : side) {
        cuts.push_back(f.from_m);
        cuts.push_back(f.to_m);
      }
    }
    std::sort(cuts.begin(), cuts.end());
    std::vector<Piece> pieces;
    for (std::size_t k = 0; k + 1 < cuts.size(); ++k) {
      if (cuts[k + 1] - cuts[k] <= kMinPieceM) continue;
      Piece p{cuts[k], cuts[k + 1], {std::nan(""), std::nan("")}};
      const double mid = 0.5 * (p.from_m + p.to_m);
      for (int s = 0; s < 2; ++s) {
        for (const Facade& f : sides[s]) {
          if (f.from_m <= mid && mid <= f.to_m && !(p.height_m[s] >= f.height_m)) p.height_m[s] = f.height_m;
        }
      }
      pieces.push_back(p);
    }
    if (pieces.empty()) pieces.push_back({0.0, length, {std::nan(""), std::nan("")}});
    // Last pieces may end a hair short of the node after the sort (cuts are exact): snap the ends.
    pieces.front().from_m = 0.0;
    pieces.back().to_m = length;

    // Group pieces: a new section where a side's height range would exceed split_height_m, if
    // both the section so far and the rest of the segment are at least min_section_m long.
    std::size_t first = 0;
    double lo[2], hi[2];
    const auto reset = [&] {
      for (int s = 0; s < 2; ++s) {
        lo[s] = std::numeric_limits<double>::infinity();
        hi[s] = -std::numeric_limits<double>::infinity();
      }
    };
    reset();
    for (std::size_t k = 0; k < pieces.size(); ++k) {
      bool spread = false;
      for (int s = 0; s < 2; ++s) {
        const double h = pieces[k].height_m[s];
        if (built(h)) spread = spread || std::max(hi[s], h) - std::min(lo[s], h) > options_.split_height_m;
      }
      const double at = pieces[k].from_m;
      if (spread && at - pieces[first].from_m >= options_.min_section_m &&
          length - at >= options_.min_section_m) {
        emit(index, facade_width_m, a, dir, pieces, first, k, out);
        first = k;
        reset();
      }
      for (int s = 0; s < 2; ++s) {
        const double h = pieces[k].height_m[s];
        if (built(h)) {
          lo[s] = std::min(lo[s], h);
          hi[s] = std::max(hi[s], h);
        }
      }
    }
    emit(index, facade_width_m, a, dir, pieces, first, pieces.size(), out);
  }

 private:
  // Adds the building's facade edges on either facade line (left: -half, right: +half across).
  static void facing(const map::Building& bld, const Eigen::Vector2d& a, const Eigen::Vector2d& dir,
                     double length, double half, std::vector<Facade> (&sides)[2]) {
    const Eigen::Vector2d right(dir.y(), -dir.x());
    const auto& f = bld.footprint_en_m;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    for (const auto& p : f) centroid += p;
    centroid /= static_cast<double>(f.size());
    const double across_centre = (centroid - a).dot(right);
    for (std::size_t i = 0; i < f.size(); ++i) {
      const Eigen::Vector2d p = f[i] - a, q = f[(i + 1) % f.size()] - a;
      const double vp = p.dot(right), vq = q.dot(right);
      for (int s = 0; s < 2; ++s) {
        const double line = s == 0 ? -half : half;
        // On the line, and the building behind it (away from the street).
        if (std::abs(vp - line) > kOnLineM || std::abs(vq - line) > kOnLineM) continue;
        if (s == 0 ? !(across_centre < line) : !(across_centre > line)) continue;
        const double u0 = std::max(0.0, std::min(p.dot(dir), q.dot(dir)));
        const double u1 = std::min(length, std::max(p.dot(dir), q.dot(dir)));
        if (u1 - u0 > kMinPieceM) sides[s].push_back({u0, u1, bld.height_m});
      }
    }
  }

  void emit(std::size_t index, double facade_width_m, const Eigen::Vector2d& a, const Eigen::Vector2d& dir,
            const std::vector<Piece>& pieces, std::size_t first, std::size_t end,
            trench::SectionSet& out) const {
    const map::RoadSegment& seg = map_.segments[index];
    trench::SectionRecord r;
    r.segment = seg.id;
    const double from_m = pieces[first].from_m, to_m = pieces[end - 1].to_m;
    r.line_en_m = {
        from_m == 0.0 ? a : Eigen::Vector2d(a + dir * from_m),
        to_m == pieces.back().to_m ? map_.nodes[seg.to_node].en_m : Eigen::Vector2d(a + dir * to_m)};
    gnss::StreetSection& m = r.model;
    m.width_m = facade_width_m;
    const SideStats left = side_stats(pieces, first, end, 0), right = side_stats(pieces, first, end, 1);
    const double antenna = traffic_.antenna_height_m;
    m.height_left_m = left.built_m > 0.0 ? std::max(0.0, left.mean_m - antenna) : 0.0;
    m.height_right_m = right.built_m > 0.0 ? std::max(0.0, right.mean_m - antenna) : 0.0;
    const double built_m = left.built_m + right.built_m;
    m.height_sigma_m = built_m > 0.0 ? std::sqrt((left.sum_sq_m3 + right.sum_sq_m3) / built_m) : 0.0;

    // The lanes of from -> to travel as VehicleMotion::lane_offset places them.
    const double carriageway = seg.width_m > 0 ? seg.width_m : 3.5 * std::max(1, seg.lanes);
    const int lanes = seg.oneway ? std::max(1, seg.lanes) : std::max(1, seg.lanes / 2);
    const double spacing = seg.oneway ? carriageway / lanes : carriageway / (2.0 * lanes);
    const double centre_offset =
        seg.oneway ? 0.0 : 0.25 * carriageway;  // mean lane centre, right of the line
    const double wander = traffic_.lateral_wander_max_m;
    const double variance = spacing * spacing * (lanes * lanes - 1) / 12.0 + wander * wander / 6.0;
    m.lateral_p = std::clamp(0.5 + centre_offset / facade_width_m, 0.0, 1.0);
    m.lateral_min_p = std::clamp(0.5 - 0.5 * carriageway / facade_width_m, 0.0, m.lateral_p);
    m.lateral_max_p = std::clamp(0.5 + 0.5 * carriageway / facade_width_m, m.lateral_p, 1.0);
    m.lateral_sigma_p = std::sqrt(variance) / facade_width_m;
    const double az = std::atan2(dir.x(), dir.y());
    m.azimuth_rad = az < 0.0 ? az + 2.0 * std::numbers::pi : az;
    m.index = static_cast<std::uint32_t>(out.sections.size());
    r.origin = trench::SectionOrigin::Truth;
    r.antenna_height_m = antenna;
    out.sections.push_back(std::move(r));
  }

  const map::CityMap& map_;
  const TrafficOptions& traffic_;
  const TrueSectionOptions& options_;
  Tree tree_;
};

}  // namespace

trench::SectionSet true_sections(const map::CityMap& map, const SceneStreets& streets,
                                 const TrafficOptions& traffic, const TrueSectionOptions& options) {
  if (streets.facade_width_m.size() != map.segments.size())
    throw std::invalid_argument("true sections: " + std::to_string(streets.facade_width_m.size()) +
                                " facade widths for " + std::to_string(map.segments.size()) + " segments");
  if (!(options.split_height_m >= 0.0) || !(options.min_section_m >= 0.0))
    throw std::invalid_argument("true sections: split_height_m and min_section_m must be >= 0");
  trench::SectionSet set;
  set.origin = map.origin;
  const SectionBuilder builder(map, traffic, options);
  for (std::size_t i = 0; i < map.segments.size(); ++i) {
    if (!(streets.facade_width_m[i] > 0.0))
      throw std::invalid_argument("true sections: segment '" + map.segments[i].id + "' has no facade width");
    builder.segment(i, streets.facade_width_m[i], set);
  }
  return set;
}

}  // namespace urbantoll::sim
