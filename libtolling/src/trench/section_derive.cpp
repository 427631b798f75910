// Street sections from the map (the Urban Trench's W, H, P per stretch of road): perpendicular
// profiles from each segment's centre line to the first facade (rays against the buildings' edges,
// found through a Boost.Geometry R-tree), medians and MAD per run, a robust change-point split.
#include "tolling/trench/section_derive.hpp"

#include <algorithm>
#include <array>
#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "tolling/map/footprint.hpp"

namespace urbantoll::trench {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;
using BPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BBox = bg::model::box<BPoint>;

// Tuning constants of the method (the options' defaults are explained after them).

// MAD -> one sigma for normally distributed values (1 / Phi^-1(3/4)).
constexpr double kMadToSigma = 1.4826;
// Hits closer together than this along a ray are one hit (a corner shared by two edges, two
// buildings sharing a wall); 1 mm is far below any map's precision and far above rounding.
constexpr double kSameHitM = 1e-3;
// A vehicle is somewhere in its direction's lanes: uniform across them, sigma = width / sqrt(12).
const double kUniformSigma = 1.0 / std::sqrt(12.0);

// Why the defaults of DeriveOptions are what they are:
// - profile_spacing_m 5 m: building frontages are 8-30 m (Nantes houses to Haussmann blocks), so
//   every building is seen by one to six profiles, and a 20 m section has four of them; closer
//   spacing adds cost without information (the facade line is straight between corners).
// - min_profiles_per_segment 3: the smallest set whose median rejects one outlier (a ray through
//   a gap or down a side street); OSM splits ways into short segments at every node.
// - max_facade_distance_m 40 m: half of the widest street we model (80 m, facade to facade; the
//   Grands Boulevards are 30 m) plus margin; beyond it a 20 m wall masks less than 27 degrees of
//   elevation, little more than the elevation mask, so the side is treated as open.
// - antenna_height_m 1.5 m: a car roof antenna (the simulator's and the paper's vehicle).
// - min_section_length_m 20 m: four profiles at 5 m (enough for a median and a MAD), and longer
//   than a side street's mouth (12-14 m), so that a crossing is not made a section of its own.
// - width_change_m / height_change_m 4 m: more than a storey (3 m) and more than the MAD-sigma of
//   the regular variation between neighbouring buildings of one street (2-3 m in the paper's sites),
//   less than the jumps that change the masking (a 4 m higher wall at 10 m masks ~ 10 degrees more).
// - open_side_fraction 0.5: the side is open when most profiles see no facade (the median distance
//   is beyond reach); gaps between buildings below that are part of a closed street.
// - min_segment_length_m 1 m: shorter segments are artefacts (two nodes at one place) with no
//   direction to cast profiles from.
// - lane_width_m 3.25 m: the OSM import's lane width (docs/map-import.md).
// - default_lateral_p 0.5: the middle of the street, the least committal guess.
// - guessed_height_sigma_m 5 m: a city default height (10 m) against real heights of 5-25 m (one
//   to seven storeys): the MAD of equal defaults (0) would claim a certainty there is not.

/// A building edge for the ray casts: a -> b with the building's outward normal.
struct Edge {
  Eigen::Vector2d a, b;
  Eigen::Vector2d outward;  // unit, pointing out of the footprint
  std::uint32_t building = 0;
};

enum class HitKind { None, Facade, Inside };

struct Hit {
  HitKind kind = HitKind::None;
  double distance_m = 0.0;
  std::uint32_t building = 0;
};

double cross(const Eigen::Vector2d& u, const Eigen::Vector2d& v) { return u.x() * v.y() - u.y() * v.x(); }

/// The buildings' edges in an R-tree of their bounding boxes (packed at construction).
class FacadeIndex {
 public:
  explicit FacadeIndex(const std::vector<map::Building>& buildings) {
    std::vector<std::pair<BBox, std::uint32_t>> boxes;
    for (std::size_t i = 0; i < buildings.size(); ++i) {
      const auto& ring = buildings[i].footprint_en_m;
      if (ring.size() < 3) continue;
      // Footprints are counter-clockwise after the import's cleaning; a map built by hand may not
      // be, so the outward side comes from the ring's own orientation.
      const bool ccw = map::signed_area_m2(ring) >= 0.0;
      for (std::size_t k = 0; k < ring.size(); ++k) {
        const Eigen::Vector2d& a = ring[k];
        const Eigen::Vector2d& b = ring[(k + 1) % ring.size()];
        const Eigen::Vector2d e = b - a;
        if (e.norm() < kSameHitM) continue;
        const Eigen::Vector2d right_normal = Eigen::Vector2d(e.y(), -e.x()).normalized();
        edges_.push_back(
            {a, b, ccw ? right_normal : Eigen::Vector2d(-right_normal), static_cast<std::uint32_t>(i)});
        boxes.emplace_back(BBox(BPoint(std::min(a.x(), b.x()), std::min(a.y(), b.y())),
                                BPoint(std::max(a.x(), b.x()), std::max(a.y(), b.y()))),
                           static_cast<std::uint32_t>(edges_.size() - 1));
      }
    }
    tree_ = Tree(boxes.begin(), boxes.end());  // the range constructor packs the tree (STR)
  }

  /// The first edge met by the ray origin + t dir, 0 <= t <= reach (dir a unit vector). A first
  /// edge crossed from the inside means the origin lies in a footprint (or footprints overlap it).
  Hit cast(const Eigen::Vector2d& origin, const Eigen::Vector2d& dir, double reach) const {
    const Eigen::Vector2d end = origin + reach * dir;
    const BBox box(BPoint(std::min(origin.x(), end.x()), std::min(origin.y(), end.y())),
                   BPoint(std::max(origin.x(), end.x()), std::max(origin.y(), end.y())));
    candidates_.clear();
    tree_.query(bgi::intersects(box), std::back_inserter(candidates_));
    Hit best;
    double best_t = std::numeric_limits<double>::infinity();
    bool best_entering = false;
    for (const auto& [unused_box, index] : candidates_) {
      const Edge& e = edges_[index];
      const Eigen::Vector2d s = e.b - e.a;
      const double denom = cross(dir, s);
      if (std::abs(denom) < 1e-12 * s.norm()) continue;  // parallel: the edges at its ends count
      const Eigen::Vector2d w = e.a - origin;
      const double t = cross(w, s) / denom;
      const double u = cross(w, dir) / denom;
      if (t < 0.0 || t > reach || u < -1e-9 || u > 1.0 + 1e-9) continue;
      const bool entering = e.outward.dot(dir) < 0.0;
      // Nearest first; at one place (a corner, a shared wall) an entering edge wins, so that a ray
      // grazing a corner from outside is a facade hit, not "inside".
      const bool nearer = t < best_t - kSameHitM;
      const bool same_place = std::abs(t - best_t) <= kSameHitM;
      if (nearer || (same_place && entering && !best_entering)) {
        best_t = nearer ? t : std::min(t, best_t);
        best_entering = entering;
        best = Hit{entering ? HitKind::Facade : HitKind::Inside, t, e.building};
      }
    }
    return best;
  }

 private:
  using Tree = bgi::rtree<std::pair<BBox, std::uint32_t>, bgi::quadratic<16>>;
  std::vector<Edge> edges_;
  Tree tree_;
  mutable std::vector<std::pair<BBox, std::uint32_t>> candidates_;  // reused between casts
};

/// One side of one profile.
struct SideReading {
  bool open = true;         // no facade within reach
  double distance_m = 0.0;  // to the facade (valid when !open)
  double height_m = 0.0;    // of the building hit (valid when !open)
  bool guessed = false;     // that building's height is the city default
};

struct Profile {
  double along_m = 0.0;
  SideReading left, right;
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

/// Median and MAD-based sigma.
std::pair<double, double> median_sigma(const std::vector<double>& v) {
  const double m = median(v);
  std::vector<double> dev;
  dev.reserve(v.size());
  for (const double x : v) dev.push_back(std::abs(x - m));
  return {m, kMadToSigma * median(std::move(dev))};
}

/// Sum of absolute deviations from the median (the L1 cost of one run for the change-point search).
double l1_cost(std::vector<double> v) {
  const double m = median(v);
  double c = 0.0;
  for (const double x : v) c += std::abs(x - m);
  return c;
}

/// The three series the split looks at, per profile: W (an open side counts at the reach), H_left
/// and H_right (an open side counts 0), so that a side opening up (a square, a park) is a change.
struct Series {
  std::vector<double> width, height_left, height_right;
};

Series series_of(const std::vector<Profile>& profiles, double reach) {
  Series s;
  for (const auto& p : profiles) {
    s.width.push_back((p.left.open ? reach : p.left.distance_m) +
                      (p.right.open ? reach : p.right.distance_m));
    s.height_left.push_back(p.left.open ? 0.0 : p.left.height_m);
    s.height_right.push_back(p.right.open ? 0.0 : p.right.height_m);
  }
  return s;
}

std::vector<double> slice(const std::vector<double>& v, std::size_t i0, std::size_t i1) {
  return {v.begin() + static_cast<std::ptrdiff_t>(i0), v.begin() + static_cast<std::ptrdiff_t>(i1)};
}

/// Binary segmentation of profiles [i0, i1): the cut minimising the summed L1 cost of both parts
/// (each series scaled by its threshold), kept when a part's median differs from the other's by
/// more than the threshold in some series and both parts are at least min_section_length_m long;
/// then the same on both parts. A robust change-point search: medians, not means, so one odd
/// building or a ray through a gap moves nothing. `bounds[i]` is where the run starting at profile
/// i begins along the segment (midway between profiles), bounds[n] the segment's length.
void split_runs(const Series& s, const std::vector<double>& bounds, std::size_t i0, std::size_t i1,
                const DeriveOptions& o, std::vector<std::size_t>& cuts) {
  std::size_t best_k = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t k = i0 + 1; k < i1; ++k) {
    if (bounds[k] - bounds[i0] < o.min_section_length_m || bounds[i1] - bounds[k] < o.min_section_length_m)
      continue;
    const double cost =
        (l1_cost(slice(s.width, i0, k)) + l1_cost(slice(s.width, k, i1))) / o.width_change_m +
        (l1_cost(slice(s.height_left, i0, k)) + l1_cost(slice(s.height_left, k, i1))) / o.height_change_m +
        (l1_cost(slice(s.height_right, i0, k)) + l1_cost(slice(s.height_right, k, i1))) / o.height_change_m;
    if (cost < best_cost) {
      best_cost = cost;
      best_k = k;
    }
  }
  if (best_k == 0) return;
  const auto change = [&](const std::vector<double>& v) {
    return std::abs(median(slice(v, i0, best_k)) - median(slice(v, best_k, i1)));
  };
  const bool significant = change(s.width) > o.width_change_m || change(s.height_left) > o.height_change_m ||
                           change(s.height_right) > o.height_change_m;
  if (!significant) return;
  split_runs(s, bounds, i0, best_k, o, cuts);
  cuts.push_back(best_k);
  split_runs(s, bounds, best_k, i1, o, cuts);
}

/// One side of a run: open, or the facade's median distance and the building's median height.
struct SideStats {
  bool open = true;
  double distance_m = 0.0, distance_sigma_m = 0.0;
  double height_m = 0.0, height_sigma_m = 0.0;
  bool guessed = false;
};

SideStats side_stats(const std::vector<Profile>& profiles, std::size_t i0, std::size_t i1, bool left,
                     const DeriveOptions& o) {
  std::vector<double> d, h;
  bool guessed = false;
  for (std::size_t i = i0; i < i1; ++i) {
    const SideReading& r = left ? profiles[i].left : profiles[i].right;
    if (r.open) continue;
    d.push_back(r.distance_m);
    h.push_back(r.height_m);
    guessed = guessed || r.guessed;
  }
  SideStats st;
  const double open_share = 1.0 - static_cast<double>(d.size()) / static_cast<double>(i1 - i0);
  if (d.empty() || open_share > o.open_side_fraction) {
    // Nothing (or mostly nothing) within reach: the wall, if any, is at least that far. H = 0
    // makes its distance irrelevant to the model (only the opposite wall's distance from the
    // vehicle enters, and that stays exact), so the reach stands in for it.
    st.distance_m = o.max_facade_distance_m;
    return st;
  }
  // Medians over the profiles that hit: the facade line and its buildings; the open profiles
  // (gaps, side streets) only decide whether the side is open.
  st.open = false;
  std::tie(st.distance_m, st.distance_sigma_m) = median_sigma(d);
  std::tie(st.height_m, st.height_sigma_m) = median_sigma(h);
  st.guessed = guessed;
  return st;
}

/// The centre of the lanes of the vehicle's direction, from the centre line, positive to the right
/// of from -> to; and the spread of that position (one sigma, metres).
struct LanePosition {
  bool known = false;
  double offset_m = 0.0, sigma_m = 0.0, carriageway_m = 0.0;
};

LanePosition lane_position(const map::RoadSegment& seg, const DeriveOptions& o) {
  LanePosition lp;
  lp.carriageway_m = seg.width_m > 0.0 ? seg.width_m : (seg.lanes >= 1 ? seg.lanes * o.lane_width_m : 0.0);
  if (!(lp.carriageway_m > 0.0)) return lp;  // neither width nor lanes: P = default_lateral_p
  lp.known = true;
  const double side = o.driving_side == DrivingSide::Right ? 1.0 : -1.0;
  if (seg.oneway) {
    // One-way: every lane is the vehicle's: the middle of the carriageway.
    lp.offset_m = 0.0;
    lp.sigma_m = lp.carriageway_m * kUniformSigma;
  } else {
    // Two-way: the vehicle's lanes (lanes / 2 of them) fill the half of the carriageway on its
    // driving side; the middle of those lanes is a quarter of the carriageway from the centre
    // line, whatever their number (the simulator's vehicles average to the same place).
    lp.offset_m = side * 0.25 * lp.carriageway_m;
    lp.sigma_m = 0.5 * lp.carriageway_m * kUniformSigma;
  }
  return lp;
}

double wrap_two_pi(double a) {
  const double w = std::fmod(a, 2.0 * std::numbers::pi);
  return w < 0.0 ? w + 2.0 * std::numbers::pi : w;
}

}  // namespace

std::string DeriveOptions::validate() const {
  const auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(profile_spacing_m)) return "profile spacing must be a positive number of metres";
  if (min_profiles_per_segment < 1) return "min profiles per segment must be at least 1";
  if (!positive(max_facade_distance_m) || max_facade_distance_m > 500.0)
    return "max facade distance must be in (0, 500] m";
  if (!std::isfinite(antenna_height_m) || antenna_height_m < 0.0 || antenna_height_m > 10.0)
    return "antenna height must be in [0, 10] m";
  if (!std::isfinite(min_section_length_m) || min_section_length_m < 0.0)
    return "min section length must be >= 0 m";
  if (!positive(width_change_m)) return "width change threshold must be > 0 m";
  if (!positive(height_change_m)) return "height change threshold must be > 0 m";
  if (!(open_side_fraction > 0.0 && open_side_fraction <= 1.0)) return "open side fraction must be in (0, 1]";
  if (!std::isfinite(min_segment_length_m) || min_segment_length_m < 0.0)
    return "min segment length must be >= 0 m";
  if (!positive(lane_width_m)) return "lane width must be > 0 m";
  if (!(default_lateral_p >= 0.0 && default_lateral_p <= 1.0)) return "default P must be in [0, 1]";
  if (!std::isfinite(guessed_height_sigma_m) || guessed_height_sigma_m < 0.0)
    return "guessed height sigma must be >= 0 m";
  return {};
}

std::string DeriveSummary::to_string() const {
  std::ostringstream o;
  o << "segments " << segments << " (skipped short " << segments_skipped_short << ", without section "
    << segments_without_section << ", split " << segments_split << "); sections " << sections
    << " (open both sides skipped " << sections_open_skipped << ", open left " << sections_open_left
    << ", open right " << sections_open_right << ", height guessed " << sections_height_guessed
    << ", no lane info " << sections_no_lane_info << "); profiles " << profiles << " (inside a building "
    << profiles_inside_building << ", open left " << profiles_open_left << ", open right "
    << profiles_open_right << "); median W " << width_median_m << " m, median H " << height_median_m << " m";
  return o.str();
}

SectionSet derive_sections(const map::CityMap& map, const DeriveOptions& o, DeriveSummary* summary_out) {
  if (const std::string why = o.validate(); !why.empty())
    throw std::invalid_argument("trench derive options: " + why);
  DeriveSummary sum;
  SectionSet set;
  set.origin = map.origin;
  const FacadeIndex index(map.buildings);
  const double reach = o.max_facade_distance_m;

  const auto read_side = [&](const Hit& hit) {
    SideReading r;
    if (hit.kind != HitKind::Facade) return r;
    const map::Building& b = map.buildings[hit.building];
    r.open = false;
    r.distance_m = hit.distance_m;
    r.height_m = b.height_m;
    r.guessed = b.height_source == map::HeightSource::CityDefault;
    return r;
  };

  std::vector<double> widths, heights;
  for (const auto& seg : map.segments) {
    ++sum.segments;
    const Eigen::Vector2d a = map.nodes.at(seg.from_node).en_m;
    const Eigen::Vector2d b = map.nodes.at(seg.to_node).en_m;
    const double length = (b - a).norm();
    if (!(length >= o.min_segment_length_m) || length <= 0.0) {
      ++sum.segments_skipped_short;
      continue;
    }
    const Eigen::Vector2d dir = (b - a) / length;
    const Eigen::Vector2d left_n(-dir.y(), dir.x());  // 90 degrees counter-clockwise: the left

    // Profiles at the middles of n equal pieces: none on the end nodes, where the rays would run
    // along the crossing streets.
    const int n =
        std::max(o.min_profiles_per_segment, static_cast<int>(std::ceil(length / o.profile_spacing_m)));
    std::vector<Profile> profiles;
    for (int i = 0; i < n; ++i) {
      ++sum.profiles;
      Profile p;
      p.along_m = (i + 0.5) * length / n;
      const Eigen::Vector2d at = a + p.along_m * dir;
      const Hit hl = index.cast(at, left_n, reach);
      const Hit hr = index.cast(at, -left_n, reach);
      if (hl.kind == HitKind::Inside || hr.kind == HitKind::Inside) {
        // The road runs through a footprint (a passage, a covered street, a drawing error): the
        // distances from here measure nothing about the street.
        ++sum.profiles_inside_building;
        continue;
      }
      p.left = read_side(hl);
      p.right = read_side(hr);
      sum.profiles_open_left += p.left.open ? 1 : 0;
      sum.profiles_open_right += p.right.open ? 1 : 0;
      profiles.push_back(p);
    }
    if (profiles.empty()) {
      ++sum.segments_without_section;
      continue;
    }

    // Run boundaries midway between profiles; the first run starts at the segment's start, the
    // last ends at its end.
    std::vector<double> bounds{0.0};
    for (std::size_t i = 1; i < profiles.size(); ++i)
      bounds.push_back(0.5 * (profiles[i - 1].along_m + profiles[i].along_m));
    bounds.push_back(length);
    std::vector<std::size_t> cuts{0};
    split_runs(series_of(profiles, reach), bounds, 0, profiles.size(), o, cuts);
    cuts.push_back(profiles.size());

    const LanePosition lane = lane_position(seg, o);
    const double azimuth = wrap_two_pi(std::atan2(dir.x(), dir.y()));  // clockwise from north
    int made = 0;
    for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
      const std::size_t i0 = cuts[c], i1 = cuts[c + 1];
      const SideStats l = side_stats(profiles, i0, i1, true, o);
      const SideStats r = side_stats(profiles, i0, i1, false, o);
      if (l.open && r.open && !o.keep_open_sections) {
        ++sum.sections_open_skipped;
        continue;
      }
      SectionRecord rec;
      rec.segment = seg.id;
      rec.line_en_m = {a + bounds[i0] * dir, a + bounds[i1] * dir};
      rec.origin = SectionOrigin::Derived;
      rec.antenna_height_m = o.antenna_height_m;
      gnss::StreetSection& m = rec.model;
      m.width_m = l.distance_m + r.distance_m;
      m.height_left_m = l.open ? 0.0 : std::max(0.0, l.height_m - o.antenna_height_m);
      m.height_right_m = r.open ? 0.0 : std::max(0.0, r.height_m - o.antenna_height_m);
      m.azimuth_rad = azimuth;
      m.width_sigma_m = std::hypot(l.distance_sigma_m, r.distance_sigma_m);
      m.height_guessed = l.guessed || r.guessed;
      m.height_sigma_m = std::max(l.open ? 0.0 : l.height_sigma_m, r.open ? 0.0 : r.height_sigma_m);
      if (m.height_guessed) m.height_sigma_m = std::max(m.height_sigma_m, o.guessed_height_sigma_m);
      // The centre line lies l.distance_m from the left facade: P = (left distance + lane offset) / W.
      if (lane.known) {
        const double half = 0.5 * lane.carriageway_m;
        m.lateral_min_p = std::clamp((l.distance_m - half) / m.width_m, 0.0, 1.0);
        m.lateral_max_p = std::clamp((l.distance_m + half) / m.width_m, 0.0, 1.0);
        m.lateral_p =
            std::clamp((l.distance_m + lane.offset_m) / m.width_m, m.lateral_min_p, m.lateral_max_p);
        m.lateral_sigma_p = lane.sigma_m / m.width_m;
      } else {
        ++sum.sections_no_lane_info;
        m.lateral_p = o.default_lateral_p;
        m.lateral_sigma_p = kUniformSigma;  // anywhere across the street
      }
      m.index = static_cast<std::uint32_t>(set.sections.size());
      sum.sections_open_left += l.open ? 1 : 0;
      sum.sections_open_right += r.open ? 1 : 0;
      sum.sections_height_guessed += m.height_guessed ? 1 : 0;
      if (!l.open && !r.open) widths.push_back(m.width_m);  // an open side's W is the reach's
      if (!l.open) heights.push_back(m.height_left_m);
      if (!r.open) heights.push_back(m.height_right_m);
      set.sections.push_back(std::move(rec));
      ++made;
    }
    if (made == 0) ++sum.segments_without_section;
    if (made >= 2) ++sum.segments_split;
  }
  sum.sections = static_cast<std::int64_t>(set.sections.size());
  sum.width_median_m = median(widths);
  sum.height_median_m = median(heights);
  if (summary_out != nullptr) *summary_out = sum;
  return set;
}

}  // namespace urbantoll::trench
