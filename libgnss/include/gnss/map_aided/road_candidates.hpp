// What map-aided positioning asks of a road map (Fouque & Bonnifait): the segments near a position,
// each a straight piece of road with its height, and how far apart two places on the network are.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <span>

#include "gnss/urban_trench/street_section.hpp"

namespace urbantoll::gnss {

/// One road segment near the prior, as the solver sees it. libgnss knows no map storage: `key` is
/// the source's own number for the segment (libtolling: the index into CityMap::segments).
struct RoadCandidate {
  std::uint32_t key = 0;
  Eigen::Vector3d start_m{0, 0, 0};  // ECEF of the segment's from end, on the road surface
  Eigen::Vector3d end_m{0, 0, 0};    // ECEF of its to end
  double length_m = 0.0;             // horizontal length from -> to
  double half_width_m = 0.0;         // half the carriageway: how far off the centre line a vehicle drives
  double height_sigma_m = 0.0;       // one-sigma uncertainty of the road surface height
  bool oneway = false;               // travel from -> to only
  double distance_m = 0.0;           // horizontal distance from the query position to the segment
};

/// A place on the road network: a segment and the distance along it from its from end.
struct RoadPosition {
  std::uint32_t key = 0;
  double along_m = 0.0;
};

inline constexpr double kUnreachable_m = std::numeric_limits<double>::infinity();

class RoadCandidates {
 public:
  virtual ~RoadCandidates() = default;
  /// The segments whose centre line passes within `radius_m` (horizontally) of the ECEF position,
  /// nearest first (ties: lower key), at most out.size() of them; returns how many were written.
  /// Const calls from many threads at once must be safe; allocation-free on the hot path.
  virtual int candidates_near(const Eigen::Vector3d& ecef_m, double radius_m,
                              std::span<RoadCandidate> out) const = 0;
  /// Length of the shortest drivable path (one-way rules obeyed) from `from` to `to`, or
  /// kUnreachable_m when there is none of at most `max_m`. Same segment, forward: to.along - from.along.
  virtual double route_distance_m(const RoadPosition& from, const RoadPosition& to, double max_m) const = 0;
  /// The Urban Trench section of segment `key` at `along_m` from its from end (null: none known).
  virtual const StreetSection* section_on(std::uint32_t key, double along_m) const {
    (void)key;
    (void)along_m;
    return nullptr;
  }
};

}  // namespace urbantoll::gnss
