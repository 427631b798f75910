// The road network of map-aided positioning: libgnss's RoadCandidates over a CityMap (an R-tree of
// its segments for the candidates near a position, precomputed short routes, sections per segment).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "gnss/map_aided/road_candidates.hpp"
#include "tolling/map/city_map.hpp"
#include "tolling/trench/section_index.hpp"

namespace urbantoll::map {

/// How RoadNetwork turns a CityMap into road candidates (docs/map-import.md, "Road network").
struct RoadNetworkOptions {
  /// Ellipsoidal height of the road surface [m] (WGS-84), for every segment without an override
  /// (RoadNetwork::set_segment_height). OSM has no heights, so the default is the map origin's
  /// height_m: right when the origin was given at street level, wrong by the geoid undulation plus
  /// the terrain when it was left at load_osm's 0 m. A terrain model is out of scope.
  std::optional<double> road_height_m;
  /// One-sigma uncertainty of that height [m]. One constant height for a city is good to a few
  /// metres: central London's streets lie within about +-5 m of their mean, a geoid model is good
  /// to ~0.5 m; 3 m keeps the height constraint from pulling a fix through a bridge or an incline.
  double height_sigma_m = 3.0;
  /// Lane width [m] for segments without a width (width_m <= 0): half_width = lanes x this / 2.
  /// 3.25 m as the OSM import uses (OsmImportOptions::lane_width_m, a UK urban lane).
  double lane_width_m = 3.25;
  /// Network distance [m] up to which node-to-node route lengths are precomputed at construction.
  /// route_distance_m with max_m below this is a few table look-ups; above it a bounded Dijkstra
  /// runs per call. 250 m covers what a solver asks between consecutive epochs (a vehicle at
  /// 50 m/s moves 50 m in 1 s, plus the candidate radius at both ends) with room to spare, and
  /// costs (nodes within 250 m by road) entries of 12 bytes per node (docs).
  double route_precompute_m = 250.0;
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// Where an ECEF position projects onto one segment (horizontally, in the map's ENU frame).
struct SegmentProjection {
  double along_m = 0.0;     // from the from end to the nearest point, in [0, length_m]
  double lateral_m = 0.0;   // signed distance from the segment's line, positive right of from -> to
  double distance_m = 0.0;  // horizontal distance to the nearest point of the segment
};

/// One stretch of a route along one segment, driven from from_along_m to to_along_m (both from the
/// segment's from end; to < from when driven to -> from).
struct PathPiece {
  std::uint32_t key = 0;  // index into CityMap::segments
  double from_along_m = 0.0;
  double to_along_m = 0.0;
  double length_m() const {
    return to_along_m >= from_along_m ? to_along_m - from_along_m : from_along_m - to_along_m;
  }
};

class RoadNetwork : public gnss::RoadCandidates {
 public:
  using Options = RoadNetworkOptions;

  /// Takes (a copy of) the map. `sections`, when given, answers section_on (shared: it lives as
  /// long as the network does; its frame may differ from the map's). Throws std::invalid_argument
  /// for invalid options, a segment whose nodes do not exist or whose ends are not finite.
  explicit RoadNetwork(CityMap map, const Options& options = {},
                       std::shared_ptr<const trench::SectionIndex> sections = nullptr);
  ~RoadNetwork() override;
  RoadNetwork(RoadNetwork&&) noexcept;
  RoadNetwork& operator=(RoadNetwork&&) noexcept;
  RoadNetwork(const RoadNetwork&) = delete;
  RoadNetwork& operator=(const RoadNetwork&) = delete;

  /// gnss::RoadCandidates. Segments within radius_m (horizontal distance from the position to the
  /// segment), nearest first, ties lower key; key = index into map().segments. Writes into `out`
  /// only (keeps the out.size() nearest), allocates nothing; safe from many threads at once.
  int candidates_near(const Eigen::Vector3d& ecef_m, double radius_m,
                      std::span<gnss::RoadCandidate> out) const override;
  /// gnss::RoadCandidates. along_m is clamped to [0, length] of its segment; an unknown key or a
  /// non-finite input gives kUnreachable_m. Allocation-free for max_m <= route_precompute_m (table
  /// look-ups), else a bounded Dijkstra with per-thread scratch (allocates only while it grows).
  double route_distance_m(const gnss::RoadPosition& from, const gnss::RoadPosition& to,
                          double max_m) const override;
  /// The shortest drivable path from `from` to `to` of at most max_m, as the pieces driven in order
  /// (one-way rules obeyed; zero-length pieces left out, a single zero-length piece when from and to
  /// are the same place): the route route_distance_m measures, its length equal to that distance up
  /// to rounding. Nullopt when unreachable within max_m (or an unknown key / non-finite input).
  /// Allocates (a bounded Dijkstra with predecessors per call); safe from many threads at once.
  std::optional<std::vector<PathPiece>> route_path(const gnss::RoadPosition& from,
                                                   const gnss::RoadPosition& to, double max_m) const;
  /// East/north [m] (map frame) of the point along_m from segment `key`'s from end (clamped to the
  /// segment). Throws std::out_of_range for an unknown key.
  Eigen::Vector2d point_en(std::uint32_t key, double along_m) const;
  /// Horizontal length of segment `key` between its nodes' east/north points (the length routes
  /// use; RoadSegment::length_m may differ by the import's rounding). Throws std::out_of_range.
  double segment_length_m(std::uint32_t key) const;
  /// gnss::RoadCandidates. Of the sections of segment `key`, the one whose extent (its line's ends
  /// projected onto the segment) contains along_m, else the nearest one; ties lower section index.
  /// Null when the network has no section index or the segment has no section.
  const gnss::StreetSection* section_on(std::uint32_t key, double along_m) const override;

  const CityMap& map() const;
  const Options& options() const;
  /// Throws std::out_of_range for key >= map().segments.size().
  const RoadSegment& segment(std::uint32_t key) const;
  /// The key of the segment with that id, if any.
  std::optional<std::uint32_t> key_of(const std::string& id) const;
  /// Throws std::out_of_range for an unknown key.
  SegmentProjection project(std::uint32_t key, const Eigen::Vector3d& ecef_m) const;

  /// Road surface height (ellipsoidal, m) of one segment, overriding road_height_m. Not thread-safe:
  /// call before sharing the network. Throws std::out_of_range (key), std::invalid_argument (h).
  void set_segment_height(std::uint32_t key, double height_m);
  /// The same for every key whose entry is finite (NaN: keep), e.g. GeoJsonRoadReport's heights.
  /// Throws std::invalid_argument when the table is longer than the map's segments.
  void set_segment_heights(std::span<const double> height_m);
  double segment_height_m(std::uint32_t key) const;
  /// Node pairs held by the route table (12 bytes each).
  std::size_t route_table_entries() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::map
