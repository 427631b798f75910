// The road network: every segment's bounding box in a Boost.Geometry R*-tree (bulk-loaded) in the
// map's ENU frame; candidates come from a box query of the radius, each segment measured exactly and
// kept sorted in the caller's buffer. Routes: node-to-node lengths up to route_precompute_m in a
// per-node sorted table (CSR), a bounded Dijkstra beyond it.
#include "tolling/map/road_network.hpp"

// Boost 1.74's math constants (pulled in by Boost.Geometry) include a header it itself deprecates.
#define BOOST_ALLOW_DEPRECATED_HEADERS

#include <algorithm>
#include <array>
#include <boost/geometry/geometries/box.hpp>
#include <boost/geometry/geometries/point.hpp>
#include <boost/geometry/index/rtree.hpp>
#include <boost/iterator/function_output_iterator.hpp>
#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "tolling/map/local_frame.hpp"

namespace urbantoll::map {

namespace {

namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using BgPoint = bg::model::point<double, 2, bg::cs::cartesian>;
using BgBox = bg::model::box<BgPoint>;
using TreeValue = std::pair<BgBox, std::uint32_t>;  // a segment's bounding box, its key
using Tree = bgi::rtree<TreeValue, bgi::rstar<16>>;

constexpr double kMinLengthM = 1e-9;  // shorter segments (coincident ends) have no direction

/// A segment's geometry as the queries need it.
struct SegmentGeometry {
  Eigen::Vector2d start = Eigen::Vector2d::Zero();
  Eigen::Vector2d dir = Eigen::Vector2d::UnitX();  // unit vector from -> to (east when no length)
  double length_m = 0.0;
  double half_width_m = 0.0;
  double height_m = 0.0;
  Eigen::Vector3d ecef_from = Eigen::Vector3d::Zero(), ecef_to = Eigen::Vector3d::Zero();
};

/// One directed edge of the node graph.
struct Edge {
  std::uint32_t to = 0;
  std::uint32_t key = 0;  // the segment driven (route_path's pieces)
  double length_m = 0.0;
};

/// A section of a segment and its extent along the segment.
struct SegmentSection {
  std::uint32_t index = 0;  // in the SectionIndex
  double begin_m = 0.0, end_m = 0.0;
};

/// A node where a route leaves or joins a segment, and the cost of that stretch of the segment.
struct Port {
  std::uint32_t node = 0;
  double cost_m = 0.0;
};

/// Per-thread Dijkstra scratch: distances stamped by generation (no clearing per call), the heap.
struct DijkstraScratch {
  std::vector<double> dist;
  std::vector<std::uint32_t> stamp;
  std::vector<std::pair<double, std::uint32_t>> heap;
  std::uint32_t generation = 0;

  void prepare(std::size_t nodes) {
    if (stamp.size() < nodes) {
      dist.resize(nodes);
      stamp.resize(nodes, 0);
    }
    heap.clear();
    if (++generation == 0) {  // wrapped: old stamps would look current
      std::fill(stamp.begin(), stamp.end(), 0);
      generation = 1;
    }
  }
  double get(std::uint32_t n) const {
    return stamp[n] == generation ? dist[n] : std::numeric_limits<double>::infinity();
  }
  bool relax(std::uint32_t n, double d) {
    if (!(d < get(n))) return false;
    stamp[n] = generation;
    dist[n] = d;
    heap.emplace_back(d, n);
    std::push_heap(heap.begin(), heap.end(), std::greater<>());
    return true;
  }
};

DijkstraScratch& thread_scratch() {
  // Per thread so that const calls from many threads share nothing; it grows to the largest network
  // seen and then no longer allocates.
  thread_local DijkstraScratch scratch;
  return scratch;
}

bool better_candidate(double d, std::uint32_t key, const gnss::RoadCandidate& c) {
  return d < c.distance_m || (d == c.distance_m && key < c.key);
}

}  // namespace

struct RoadNetwork::Impl {
  CityMap map;
  Options options;
  std::shared_ptr<const trench::SectionIndex> sections;
  Eigen::Vector3d origin_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ecef_to_enu = Eigen::Matrix3d::Identity();
  std::vector<SegmentGeometry> geometry;
  Tree tree;
  std::unordered_map<std::string, std::uint32_t> by_id;
  std::vector<std::uint32_t> edge_offsets;  // CSR: node n's edges are [offsets[n], offsets[n + 1])
  std::vector<Edge> edges;
  std::vector<std::uint32_t> table_offsets;  // CSR of the route table, nodes ascending per row
  std::vector<std::uint32_t> table_node;
  std::vector<double> table_dist_m;
  std::vector<std::uint32_t> section_offsets;  // CSR: key k's sections
  std::vector<SegmentSection> segment_sections;

  Impl(CityMap m, const Options& o, std::shared_ptr<const trench::SectionIndex> s)
      : map(std::move(m)), options(o), sections(std::move(s)) {
    if (const std::string e = options.validate(); !e.empty())
      throw std::invalid_argument("road network: " + e);
    origin_ecef = gnss::geodetic_to_ecef(map.origin);
    ecef_to_enu = gnss::ecef_to_enu_rotation(map.origin.lat_rad, map.origin.lon_rad);
    build_geometry();
    build_graph();
    build_route_table();
    build_sections();
  }

  Eigen::Vector2d to_en(const Eigen::Vector3d& ecef) const {
    return (ecef_to_enu * (ecef - origin_ecef)).head<2>();
  }

  void build_geometry() {
    const double height = options.road_height_m.value_or(map.origin.height_m);
    std::vector<TreeValue> values;
    values.reserve(map.segments.size());
    geometry.resize(map.segments.size());
    for (std::size_t k = 0; k < map.segments.size(); ++k) {
      const RoadSegment& s = map.segments[k];
      const std::string where = "road network: segment " + std::to_string(k) + " ('" + s.id + "')";
      if (s.from_node >= map.nodes.size() || s.to_node >= map.nodes.size())
        throw std::invalid_argument(where + ": refers to a node that does not exist");
      const Eigen::Vector2d a = map.nodes[s.from_node].en_m, b = map.nodes[s.to_node].en_m;
      if (!a.allFinite() || !b.allFinite()) throw std::invalid_argument(where + ": non-finite end");
      SegmentGeometry& g = geometry[k];
      g.start = a;
      g.length_m = (b - a).norm();
      if (g.length_m > kMinLengthM) g.dir = (b - a) / g.length_m;
      const double width = s.width_m > 0.0 ? s.width_m : std::max(s.lanes, 1) * options.lane_width_m;
      g.half_width_m = 0.5 * width;
      set_height(static_cast<std::uint32_t>(k), height);
      values.emplace_back(BgBox(BgPoint(std::min(a.x(), b.x()), std::min(a.y(), b.y())),
                                BgPoint(std::max(a.x(), b.x()), std::max(a.y(), b.y()))),
                          static_cast<std::uint32_t>(k));
      by_id.try_emplace(s.id, static_cast<std::uint32_t>(k));
    }
    tree = Tree(values.begin(), values.end());  // packing (STR) bulk load
  }

  void set_height(std::uint32_t key, double height_m) {
    const LocalFrame frame(map.origin);
    const RoadSegment& s = map.segments[key];
    SegmentGeometry& g = geometry[key];
    g.height_m = height_m;
    const auto at_height = [&](std::uint32_t node) {
      // The node's east/north are its geodetic position's at the origin's height (LocalFrame::to_en);
      // to_geodetic inverts that only to ~50 um at 1 km (the plane's tilt), one correction step more.
      const Eigen::Vector2d en = map.nodes[node].en_m;
      gnss::Geodetic p = frame.to_geodetic(en);
      p = frame.to_geodetic(en + (en - frame.to_en(p.lat_rad, p.lon_rad)));
      p.height_m = height_m;
      return gnss::geodetic_to_ecef(p);
    };
    g.ecef_from = at_height(s.from_node);
    g.ecef_to = at_height(s.to_node);
  }

  void build_graph() {
    std::vector<std::vector<Edge>> out(map.nodes.size());
    for (std::size_t k = 0; k < map.segments.size(); ++k) {
      const RoadSegment& s = map.segments[k];
      if (s.from_node == s.to_node) continue;  // a loop on one node shortens no route
      const auto key = static_cast<std::uint32_t>(k);
      out[s.from_node].push_back({s.to_node, key, geometry[k].length_m});
      if (!s.oneway) out[s.to_node].push_back({s.from_node, key, geometry[k].length_m});
    }
    edge_offsets.assign(1, 0);
    for (auto& list : out) {
      edges.insert(edges.end(), list.begin(), list.end());
      edge_offsets.push_back(static_cast<std::uint32_t>(edges.size()));
    }
  }

  /// Bounded Dijkstra from the sources; calls settled(node, dist) for every node settled at most
  /// max_m away, nearest first; settled returns false to stop.
  template <typename Settled>
  void dijkstra(std::span<const Port> sources, double max_m, Settled&& settled) const {
    DijkstraScratch& s = thread_scratch();
    s.prepare(map.nodes.size());
    for (const Port& p : sources) s.relax(p.node, p.cost_m);
    while (!s.heap.empty()) {
      std::pop_heap(s.heap.begin(), s.heap.end(), std::greater<>());
      const auto [d, n] = s.heap.back();
      s.heap.pop_back();
      if (d > s.get(n)) continue;  // a stale entry
      if (d > max_m || !settled(n, d)) return;
      for (std::uint32_t e = edge_offsets[n]; e < edge_offsets[n + 1]; ++e)
        s.relax(edges[e].to, d + edges[e].length_m);
    }
  }

  void build_route_table() {
    table_offsets.assign(1, 0);
    std::vector<std::pair<std::uint32_t, double>> row;
    for (std::uint32_t n = 0; n < map.nodes.size(); ++n) {
      row.clear();
      const Port source{n, 0.0};
      dijkstra(std::span(&source, 1), options.route_precompute_m, [&](std::uint32_t v, double d) {
        row.emplace_back(v, d);
        return true;
      });
      std::sort(row.begin(), row.end());
      for (const auto& [v, d] : row) {
        table_node.push_back(v);
        table_dist_m.push_back(d);
      }
      table_offsets.push_back(static_cast<std::uint32_t>(table_node.size()));
    }
  }

  double table_lookup(std::uint32_t from, std::uint32_t to) const {
    const auto first = table_node.begin() + table_offsets[from];
    const auto last = table_node.begin() + table_offsets[from + 1];
    const auto it = std::lower_bound(first, last, to);
    if (it == last || *it != to) return gnss::kUnreachable_m;
    return table_dist_m[static_cast<std::size_t>(it - table_node.begin())];
  }

  void build_sections() {
    section_offsets.assign(1, 0);
    Eigen::Vector3d set_origin = Eigen::Vector3d::Zero();
    if (sections) set_origin = gnss::geodetic_to_ecef(sections->origin());
    for (std::uint32_t k = 0; k < map.segments.size(); ++k) {
      if (sections) {
        for (const std::uint32_t i : sections->sections_for_segment(map.segments[k].id)) {
          const auto& line = sections->record(i).line_en_m;
          const auto along = [&](const Eigen::Vector2d& en) {
            const Eigen::Vector2d p =
                to_en(gnss::enu_to_ecef(Eigen::Vector3d(en.x(), en.y(), 0.0), set_origin));
            return (p - geometry[k].start).dot(geometry[k].dir);
          };
          const double a = along(line.front()), b = along(line.back());
          segment_sections.push_back({i, std::min(a, b), std::max(a, b)});
        }
      }
      section_offsets.push_back(static_cast<std::uint32_t>(segment_sections.size()));
    }
  }

  SegmentProjection project_en(std::uint32_t key, const Eigen::Vector2d& q) const {
    const SegmentGeometry& g = geometry[key];
    const Eigen::Vector2d v = q - g.start;
    SegmentProjection p;
    p.along_m = std::clamp(v.dot(g.dir), 0.0, g.length_m);
    p.lateral_m = v.x() * g.dir.y() - v.y() * g.dir.x();  // > 0: right of from -> to
    p.distance_m = (v - g.dir * p.along_m).norm();
    return p;
  }

  void fill(std::uint32_t key, double distance_m, gnss::RoadCandidate& c) const {
    const SegmentGeometry& g = geometry[key];
    c.key = key;
    c.start_m = g.ecef_from;
    c.end_m = g.ecef_to;
    c.length_m = g.length_m;
    c.half_width_m = g.half_width_m;
    c.height_sigma_m = options.height_sigma_m;
    c.oneway = map.segments[key].oneway;
    c.distance_m = distance_m;
  }

  int candidates(const Eigen::Vector2d& q, double radius_m, std::span<gnss::RoadCandidate> out) const {
    if (!q.allFinite() || !(radius_m >= 0.0) || !std::isfinite(radius_m) || out.empty()) return 0;
    std::size_t n = 0;
    const auto visit = [&](const TreeValue& v) {
      const std::uint32_t key = v.second;
      const double d = project_en(key, q).distance_m;
      if (d > radius_m) return;
      std::size_t pos = n;
      while (pos > 0 && better_candidate(d, key, out[pos - 1])) --pos;
      if (pos >= out.size()) return;  // the buffer is full of nearer ones
      const std::size_t last = std::min(n, out.size() - 1);
      for (std::size_t i = last; i > pos; --i) {  // only the sort keys move; the rest is filled below
        out[i].key = out[i - 1].key;
        out[i].distance_m = out[i - 1].distance_m;
      }
      out[pos].key = key;
      out[pos].distance_m = d;
      n = std::min(n + 1, out.size());
    };
    const BgBox box(BgPoint(q.x() - radius_m, q.y() - radius_m), BgPoint(q.x() + radius_m, q.y() + radius_m));
    tree.query(bgi::intersects(box), boost::make_function_output_iterator(visit));
    for (std::size_t i = 0; i < n; ++i) fill(out[i].key, out[i].distance_m, out[i]);
    return static_cast<int>(n);
  }

  /// The nodes a route from `p` may leave its segment by, with the cost to get there.
  int exits(const gnss::RoadPosition& p, double along_m, std::array<Port, 2>& out) const {
    const RoadSegment& s = map.segments[p.key];
    out[0] = {s.to_node, geometry[p.key].length_m - along_m};
    if (s.oneway) return 1;
    out[1] = {s.from_node, along_m};
    return 2;
  }
  /// The nodes a route may join the segment of `p` by, with the cost from there to `p`.
  int entries(const gnss::RoadPosition& p, double along_m, std::array<Port, 2>& out) const {
    const RoadSegment& s = map.segments[p.key];
    out[0] = {s.from_node, along_m};
    if (s.oneway) return 1;
    out[1] = {s.to_node, geometry[p.key].length_m - along_m};
    return 2;
  }

  double route(const gnss::RoadPosition& from, const gnss::RoadPosition& to, double max_m) const {
    if (from.key >= geometry.size() || to.key >= geometry.size()) return gnss::kUnreachable_m;
    if (!std::isfinite(from.along_m) || !std::isfinite(to.along_m) || std::isnan(max_m))
      return gnss::kUnreachable_m;
    const double a = std::clamp(from.along_m, 0.0, geometry[from.key].length_m);
    const double b = std::clamp(to.along_m, 0.0, geometry[to.key].length_m);
    double best = gnss::kUnreachable_m;
    if (from.key == to.key && (b >= a || !map.segments[from.key].oneway)) {
      best = std::abs(b - a);  // along the segment itself: no route through a node is shorter
    } else {
      std::array<Port, 2> out{}, in{};
      const int n_out = exits(from, a, out), n_in = entries(to, b, in);
      best = max_m <= options.route_precompute_m ? via_table(out, n_out, in, n_in, max_m)
                                                 : via_dijkstra(out, n_out, in, n_in, max_m);
    }
    return best <= max_m ? best : gnss::kUnreachable_m;
  }

  double via_table(const std::array<Port, 2>& out, int n_out, const std::array<Port, 2>& in, int n_in,
                   double max_m) const {
    double best = gnss::kUnreachable_m;
    for (int i = 0; i < n_out; ++i) {
      for (int j = 0; j < n_in; ++j) {
        const double ends = out[i].cost_m + in[j].cost_m;
        if (ends > max_m || ends >= best) continue;
        best = std::min(best, ends + table_lookup(out[i].node, in[j].node));
      }
    }
    return best;
  }

  double via_dijkstra(const std::array<Port, 2>& out, int n_out, const std::array<Port, 2>& in, int n_in,
                      double max_m) const {
    double best = gnss::kUnreachable_m;
    const double min_in = n_in == 1 ? in[0].cost_m : std::min(in[0].cost_m, in[1].cost_m);
    dijkstra(std::span(out.data(), static_cast<std::size_t>(n_out)), max_m, [&](std::uint32_t v, double d) {
      if (d + min_in >= best) return false;  // nothing settled later can do better
      for (int j = 0; j < n_in; ++j)
        if (in[j].node == v) best = std::min(best, d + in[j].cost_m);
      return true;
    });
    return best;
  }

  /// How route_path reached a node: the node before it and the segment between (none for a source).
  struct Reached {
    double dist_m = 0.0;
    std::uint32_t prev = 0;
    std::uint32_t key = 0;
    bool source = true;
  };

  std::optional<std::vector<PathPiece>> path(const gnss::RoadPosition& from, const gnss::RoadPosition& to,
                                             double max_m) const {
    if (from.key >= geometry.size() || to.key >= geometry.size()) return std::nullopt;
    if (!std::isfinite(from.along_m) || !std::isfinite(to.along_m) || std::isnan(max_m)) return std::nullopt;
    const double a = std::clamp(from.along_m, 0.0, geometry[from.key].length_m);
    const double b = std::clamp(to.along_m, 0.0, geometry[to.key].length_m);
    if (from.key == to.key && (b >= a || !map.segments[from.key].oneway)) {
      if (std::abs(b - a) > max_m) return std::nullopt;
      return std::vector<PathPiece>{{from.key, a, b}};
    }
    std::array<Port, 2> out{}, in{};
    const int n_out = exits(from, a, out), n_in = entries(to, b, in);
    std::unordered_map<std::uint32_t, Reached> reached;
    const std::optional<std::pair<std::uint32_t, int>> last = search(out, n_out, in, n_in, max_m, reached);
    if (!last) return std::nullopt;
    return pieces_of(from.key, a, to.key, b, last->first,
                     in[last->second].node == map.segments[to.key].from_node, reached);
  }

  /// Dijkstra with predecessors from the exits; the entry node and index of the best arrival.
  std::optional<std::pair<std::uint32_t, int>> search(
      const std::array<Port, 2>& out, int n_out, const std::array<Port, 2>& in, int n_in, double max_m,
      std::unordered_map<std::uint32_t, Reached>& reached) const {
    using Item = std::pair<double, std::uint32_t>;
    std::vector<Item> heap;
    const auto relax = [&](std::uint32_t n, Reached r) {
      const auto it = reached.find(n);
      if (it != reached.end() && !(r.dist_m < it->second.dist_m)) return;
      reached[n] = r;
      heap.emplace_back(r.dist_m, n);
      std::push_heap(heap.begin(), heap.end(), std::greater<>());
    };
    for (int i = 0; i < n_out; ++i) relax(out[i].node, {out[i].cost_m, 0, 0, true});
    const double min_in = n_in == 1 ? in[0].cost_m : std::min(in[0].cost_m, in[1].cost_m);
    double best = gnss::kUnreachable_m;
    std::optional<std::pair<std::uint32_t, int>> arrival;
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), std::greater<>());
      const auto [d, n] = heap.back();
      heap.pop_back();
      if (d > reached[n].dist_m) continue;  // a stale entry
      if (d > max_m || d + min_in >= best) break;
      for (int j = 0; j < n_in; ++j) {
        if (in[j].node == n && d + in[j].cost_m < best) {
          best = d + in[j].cost_m;
          arrival = std::pair(n, j);
        }
      }
      for (std::uint32_t e = edge_offsets[n]; e < edge_offsets[n + 1]; ++e)
        relax(edges[e].to, {d + edges[e].length_m, n, edges[e].key, false});
    }
    if (!(best <= max_m)) return std::nullopt;
    return arrival;
  }

  /// The pieces: out of the start segment, the segments back from the arrival node, into the end.
  std::vector<PathPiece> pieces_of(std::uint32_t from_key, double a, std::uint32_t to_key, double b,
                                   std::uint32_t arrival, bool enters_at_from_node,
                                   const std::unordered_map<std::uint32_t, Reached>& reached) const {
    std::vector<PathPiece> middle;
    std::uint32_t n = arrival;
    for (const Reached* r = &reached.at(n); !r->source; r = &reached.at(n)) {
      const bool forward = map.segments[r->key].to_node == n && map.segments[r->key].from_node == r->prev;
      const double len = geometry[r->key].length_m;
      middle.push_back({r->key, forward ? 0.0 : len, forward ? len : 0.0});
      n = r->prev;
    }
    const bool leaves_at_to_node = map.segments[from_key].to_node == n;
    std::vector<PathPiece> pieces;
    pieces.push_back({from_key, a, leaves_at_to_node ? geometry[from_key].length_m : 0.0});
    pieces.insert(pieces.end(), middle.rbegin(), middle.rend());
    pieces.push_back({to_key, enters_at_from_node ? 0.0 : geometry[to_key].length_m, b});
    std::erase_if(pieces, [](const PathPiece& p) { return p.length_m() == 0.0; });
    if (pieces.empty()) pieces.push_back({to_key, b, b});
    return pieces;
  }

  const gnss::StreetSection* section_on(std::uint32_t key, double along_m) const {
    if (!sections || key >= geometry.size() || std::isnan(along_m)) return nullptr;
    const SegmentSection* best = nullptr;
    double best_gap = std::numeric_limits<double>::infinity();
    for (std::uint32_t i = section_offsets[key]; i < section_offsets[key + 1]; ++i) {
      const SegmentSection& s = segment_sections[i];
      const double gap = along_m < s.begin_m ? s.begin_m - along_m : std::max(along_m - s.end_m, 0.0);
      if (gap < best_gap || (gap == best_gap && best != nullptr && s.index < best->index)) {
        best = &s;
        best_gap = gap;
      }
    }
    return best == nullptr ? nullptr : &sections->record(best->index).model;
  }
};

std::string RoadNetworkOptions::validate() const {
  if (road_height_m && !std::isfinite(*road_height_m)) return "road_height_m must be finite";
  if (!(height_sigma_m > 0.0) || !std::isfinite(height_sigma_m)) return "height_sigma_m must be > 0";
  if (!(lane_width_m > 0.0) || !std::isfinite(lane_width_m)) return "lane_width_m must be > 0";
  if (!(route_precompute_m >= 0.0) || !std::isfinite(route_precompute_m))
    return "route_precompute_m must be >= 0 (0: no table, a Dijkstra per call)";
  return {};
}

RoadNetwork::RoadNetwork(CityMap map, const Options& options,
                         std::shared_ptr<const trench::SectionIndex> sections)
    : impl_(std::make_unique<Impl>(std::move(map), options, std::move(sections))) {}
RoadNetwork::~RoadNetwork() = default;
RoadNetwork::RoadNetwork(RoadNetwork&&) noexcept = default;
RoadNetwork& RoadNetwork::operator=(RoadNetwork&&) noexcept = default;

int RoadNetwork::candidates_near(const Eigen::Vector3d& ecef_m, double radius_m,
                                 std::span<gnss::RoadCandidate> out) const {
  return impl_->candidates(impl_->to_en(ecef_m), radius_m, out);
}

double RoadNetwork::route_distance_m(const gnss::RoadPosition& from, const gnss::RoadPosition& to,
                                     double max_m) const {
  return impl_->route(from, to, max_m);
}

std::optional<std::vector<PathPiece>> RoadNetwork::route_path(const gnss::RoadPosition& from,
                                                              const gnss::RoadPosition& to,
                                                              double max_m) const {
  return impl_->path(from, to, max_m);
}

Eigen::Vector2d RoadNetwork::point_en(std::uint32_t key, double along_m) const {
  const SegmentGeometry& g = impl_->geometry.at(key);
  return g.start + g.dir * std::clamp(along_m, 0.0, g.length_m);
}

double RoadNetwork::segment_length_m(std::uint32_t key) const { return impl_->geometry.at(key).length_m; }

const gnss::StreetSection* RoadNetwork::section_on(std::uint32_t key, double along_m) const {
  return impl_->section_on(key, along_m);
}

const CityMap& RoadNetwork::map() const { return impl_->map; }

const RoadNetwork::Options& RoadNetwork::options() const { return impl_->options; }

const RoadSegment& RoadNetwork::segment(std::uint32_t key) const { return impl_->map.segments.at(key); }

std::optional<std::uint32_t> RoadNetwork::key_of(const std::string& id) const {
  const auto it = impl_->by_id.find(id);
  if (it == impl_->by_id.end()) return std::nullopt;
  return it->second;
}

SegmentProjection RoadNetwork::project(std::uint32_t key, const Eigen::Vector3d& ecef_m) const {
  if (key >= impl_->geometry.size())
    throw std::out_of_range("road network: no segment " + std::to_string(key));
  return impl_->project_en(key, impl_->to_en(ecef_m));
}

void RoadNetwork::set_segment_height(std::uint32_t key, double height_m) {
  if (key >= impl_->geometry.size())
    throw std::out_of_range("road network: no segment " + std::to_string(key));
  if (!std::isfinite(height_m)) throw std::invalid_argument("road network: segment height must be finite");
  impl_->set_height(key, height_m);
}

void RoadNetwork::set_segment_heights(std::span<const double> height_m) {
  if (height_m.size() > impl_->geometry.size())
    throw std::invalid_argument("road network: " + std::to_string(height_m.size()) + " heights for " +
                                std::to_string(impl_->geometry.size()) + " segments");
  for (std::size_t k = 0; k < height_m.size(); ++k)
    if (std::isfinite(height_m[k])) impl_->set_height(static_cast<std::uint32_t>(k), height_m[k]);
}

double RoadNetwork::segment_height_m(std::uint32_t key) const { return impl_->geometry.at(key).height_m; }

std::size_t RoadNetwork::route_table_entries() const { return impl_->table_node.size(); }

}  // namespace urbantoll::map
