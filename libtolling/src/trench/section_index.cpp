// The section index: every straight piece of every section's centre line in a Boost.Geometry R*-tree
// (bulk-loaded); a position's candidates come from a box query of the largest reach, then each
// candidate section is projected onto in full (its nearest point on the polyline) and the best
// kept: inside its extent before clamped, nearer before farther, lower index on ties.
#include "tolling/trench/section_index.hpp"

// Boost 1.74's math constants (pulled in by Boost.Geometry) include a header it itself deprecates.
#define BOOST_ALLOW_DEPRECATED_HEADERS

#include <algorithm>
#include <array>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace urbantoll::trench {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BgPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BgBox = bg::model::box<BgPoint>;
using TreeValue = std::pair<BgBox, std::uint32_t>;  // a piece's bounding box, the piece's number
using Tree = bgi::rtree<TreeValue, bgi::rstar<16>>;

constexpr double kMinPieceM = 1e-9;  // shorter pieces of a line (repeated points) are skipped

struct Piece {
  Eigen::Vector2d start;
  Eigen::Vector2d dir;  // unit vector, from -> to
  double length_m = 0.0;
  double along0_m = 0.0;  // along the section's line at the piece's start
};

struct SectionGeometry {
  std::uint32_t first_piece = 0, end_piece = 0;  // [first, end) in Impl::pieces
  double reach_m = 0.0;
};

// Where a position projects onto one section's line.
struct Projection {
  bool clamped = false;  // before the line's start or past its end
  double along_m = 0.0, lateral_m = 0.0, distance_m = 0.0;
};

}  // namespace

struct SectionIndex::Impl {
  SectionSet set;
  Options options;
  Eigen::Vector3d origin_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ecef_to_enu = Eigen::Matrix3d::Identity();
  std::vector<Piece> pieces;
  std::vector<std::uint32_t> piece_section;
  std::vector<SectionGeometry> geometry;
  std::unordered_map<std::string, std::vector<std::uint32_t>> by_segment;
  Tree tree;
  double max_reach_m = 0.0;

  Impl(SectionSet s, const Options& o) : set(std::move(s)), options(o) {
    if (const std::string e = options.validate(); !e.empty())
      throw std::invalid_argument("section index: " + e);
    origin_ecef = gnss::geodetic_to_ecef(set.origin);
    ecef_to_enu = gnss::ecef_to_enu_rotation(set.origin.lat_rad, set.origin.lon_rad);
    std::vector<TreeValue> values;
    for (std::size_t i = 0; i < set.sections.size(); ++i) {
      SectionRecord& r = set.sections[i];
      const std::string where =
          "section index: section " + std::to_string(i) + " (segment '" + r.segment + "')";
      r.model.index = static_cast<std::uint32_t>(i);
      if (!(r.model.width_m > 0.0) || !std::isfinite(r.model.width_m))
        throw std::invalid_argument(where + ": width must be > 0");
      if (r.line_en_m.size() < 2) throw std::invalid_argument(where + ": fewer than 2 points");
      SectionGeometry g;
      g.first_piece = static_cast<std::uint32_t>(pieces.size());
      g.reach_m =
          options.max_distance_m > 0.0 ? options.max_distance_m : 0.5 * r.model.width_m + options.margin_m;
      double along = 0.0;
      for (std::size_t k = 0; k + 1 < r.line_en_m.size(); ++k) {
        const Eigen::Vector2d a = r.line_en_m[k], b = r.line_en_m[k + 1];
        if (!a.allFinite() || !b.allFinite()) throw std::invalid_argument(where + ": non-finite coordinates");
        const double len = (b - a).norm();
        if (!(len > kMinPieceM)) continue;
        values.emplace_back(BgBox(BgPoint(std::min(a.x(), b.x()), std::min(a.y(), b.y())),
                                  BgPoint(std::max(a.x(), b.x()), std::max(a.y(), b.y()))),
                            static_cast<std::uint32_t>(pieces.size()));
        pieces.push_back({a, (b - a) / len, len, along});
        piece_section.push_back(static_cast<std::uint32_t>(i));
        along += len;
      }
      g.end_piece = static_cast<std::uint32_t>(pieces.size());
      if (g.end_piece == g.first_piece) throw std::invalid_argument(where + ": the line has no length");
      max_reach_m = std::max(max_reach_m, g.reach_m);
      geometry.push_back(g);
      by_segment[r.segment].push_back(static_cast<std::uint32_t>(i));
    }
    tree = Tree(values.begin(), values.end());  // packing (STR) bulk load
  }

  Projection project(std::uint32_t s, const Eigen::Vector2d& q) const {
    const SectionGeometry& g = geometry[s];
    double best_d2 = std::numeric_limits<double>::infinity();
    std::uint32_t best = g.first_piece;
    double best_t = 0.0;
    for (std::uint32_t k = g.first_piece; k < g.end_piece; ++k) {
      const Piece& p = pieces[k];
      const double t = (q - p.start).dot(p.dir);
      const Eigen::Vector2d foot = p.start + p.dir * std::clamp(t, 0.0, p.length_m);
      const double d2 = (q - foot).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = k;
        best_t = t;
      }
    }
    const Piece& p = pieces[best];
    const Eigen::Vector2d v = q - p.start;
    const double cross = v.x() * p.dir.y() - v.y() * p.dir.x();  // > 0: right of from -> to
    Projection out;
    out.distance_m = std::sqrt(best_d2);
    out.clamped = (best == g.first_piece && best_t < 0.0) || (best + 1 == g.end_piece && best_t > p.length_m);
    if (out.clamped || (best_t >= 0.0 && best_t <= p.length_m)) {
      // On the piece, or beyond an end of the line: along the piece's (extended) line.
      out.along_m = p.along0_m + best_t;
      out.lateral_m = cross;
    } else {
      // Outside a bend, nearest to an inner vertex: that vertex's along, the distance to it.
      out.along_m = p.along0_m + std::clamp(best_t, 0.0, p.length_m);
      out.lateral_m = cross >= 0.0 ? out.distance_m : -out.distance_m;
    }
    return out;
  }

  gnss::SectionMatch find(const Eigen::Vector2d& q) const {
    gnss::SectionMatch best;
    if (!q.allFinite() || pieces.empty()) return best;
    bool best_clamped = true;
    std::uint32_t best_index = 0;
    std::array<std::uint32_t, 16> seen{};
    std::size_t n_seen = 0;
    const auto visit = [&](const TreeValue& v) {
      const std::uint32_t s = piece_section[v.second];
      if (std::find(seen.begin(), seen.begin() + static_cast<std::ptrdiff_t>(n_seen), s) !=
          seen.begin() + static_cast<std::ptrdiff_t>(n_seen))
        return;
      if (n_seen < seen.size()) seen[n_seen++] = s;
      const Projection p = project(s, q);
      if (p.distance_m > geometry[s].reach_m) return;
      bool better = best.section == nullptr;
      if (!better && p.clamped != best_clamped) {
        better = !p.clamped;
      } else if (!better) {
        better = p.distance_m < best.distance_m || (p.distance_m == best.distance_m && s < best_index);
      }
      if (!better) return;
      best.section = &set.sections[s].model;
      best.along_m = p.along_m;
      best.lateral_m = p.lateral_m;
      best.distance_m = p.distance_m;
      best_clamped = p.clamped;
      best_index = s;
    };
    const BgBox box(BgPoint(q.x() - max_reach_m, q.y() - max_reach_m),
                    BgPoint(q.x() + max_reach_m, q.y() + max_reach_m));
    tree.query(bgi::intersects(box), boost::make_function_output_iterator(visit));
    return best;
  }
};

std::string SectionIndexOptions::validate() const {
  if (!(max_distance_m >= 0.0) || !std::isfinite(max_distance_m))
    return "max_distance_m must be >= 0 (0: W/2 + margin_m per section)";
  if (!(margin_m >= 0.0) || !std::isfinite(margin_m)) return "margin_m must be >= 0";
  return {};
}

SectionIndex::SectionIndex(const SectionSet& set, const Options& options)
    : impl_(std::make_unique<Impl>(set, options)) {}
SectionIndex::SectionIndex(SectionSet&& set, const Options& options)
    : impl_(std::make_unique<Impl>(std::move(set), options)) {}
SectionIndex::~SectionIndex() = default;
SectionIndex::SectionIndex(SectionIndex&&) noexcept = default;
SectionIndex& SectionIndex::operator=(SectionIndex&&) noexcept = default;

gnss::SectionMatch SectionIndex::section_at(const Eigen::Vector3d& ecef_m) const {
  const Eigen::Vector3d enu = impl_->ecef_to_enu * (ecef_m - impl_->origin_ecef);
  return impl_->find(enu.head<2>());
}

gnss::SectionMatch SectionIndex::section_at_en(const Eigen::Vector2d& en_m) const {
  return impl_->find(en_m);
}

std::size_t SectionIndex::size() const { return impl_->set.sections.size(); }

const SectionRecord& SectionIndex::record(std::uint32_t index) const { return impl_->set.sections.at(index); }

std::span<const std::uint32_t> SectionIndex::sections_for_segment(const std::string& id) const {
  const auto it = impl_->by_segment.find(id);
  if (it == impl_->by_segment.end()) return {};
  return it->second;
}

const gnss::Geodetic& SectionIndex::origin() const { return impl_->set.origin; }

const SectionIndex::Options& SectionIndex::options() const { return impl_->options; }

}  // namespace urbantoll::trench
