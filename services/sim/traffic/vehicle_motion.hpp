// A vehicle driving its route: speed profile (cruise speed by road class, acceleration and
// braking limits, slowing for turns, random stops at junctions) and lateral lane position.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "sim/signal/random.hpp"
#include "sim/traffic/route.hpp"
#include "tolling/map/city_map.hpp"

namespace urbantoll::sim {

struct TrafficOptions {
  double speed_factor_min = 0.8, speed_factor_max = 1.1;  // per vehicle, on the class speed
  double acceleration_mps2 = 1.5;
  double deceleration_mps2 = 2.5;
  double turn_speed_mps = 5.0;  // through a node where the heading changes more than ...
  double turn_angle_rad = 30.0 * 3.14159265358979323846 / 180.0;
  double stop_probability = 0.3;  // at a junction (node with 3 or more segments)
  double stop_min_s = 3.0, stop_max_s = 20.0;
  double lateral_wander_max_m = 0.3;  // weave around the lane centre: amplitude uniform in [0, max] ...
  double lateral_wander_wavelength_min_m = 200.0,
         lateral_wander_wavelength_max_m = 600.0;  // ... per distance
  double antenna_height_m = 1.5;                   // above the road (local up = 0)
  double step_s = 0.05;  // integration step (the epoch interval is cut into equal steps <= this)
};

/// Cruise speed of a road class (OSM highway tag; "scene" and unknown classes 12 m/s).
double cruise_speed_mps(const std::string& highway);

struct VehicleState {
  Eigen::Vector3d enu_m{0, 0, 0};  // antenna, map frame
  Eigen::Vector3d velocity_enu_mps{0, 0, 0};
  std::uint32_t segment = 0;
  double lateral_m = 0.0;  // offset from the segment's centre line, positive to the right of from -> to
  double speed_mps = 0.0;
  bool stopped = false;
};

/// A stretch of road driven, on the segment's centre line: along positions in metres from the
/// segment's from end (to_m < from_m when driven against the segment's direction), times in
/// seconds since the motion started. Consecutive pieces share a point: the same along on the same
/// segment (a U-turn at a dead end), else the node the two segments share.
struct DrivenPiece {
  std::uint32_t segment = 0;  // index into CityMap::segments
  bool forward = true;        // driven from_node -> to_node
  double from_m = 0.0, to_m = 0.0;
  double start_s = 0.0, end_s = 0.0;  // when the vehicle was at from_m (entered), at to_m (last moved)
};

class VehicleMotion {
 public:
  /// route must not be empty. The vehicle starts at a point of its first segment drawn uniformly
  /// (from its first quarter), at rest, in a random lane of its direction.
  VehicleMotion(const map::CityMap& m, std::vector<DirectedSegment> route, const TrafficOptions& options,
                std::uint64_t seed);

  /// Moves on by dt_s (equal steps of at most options.step_s).
  void advance(double dt_s);
  VehicleState state() const;
  double distance_m() const { return distance_m_; }
  /// The road driven so far, in driving order, at the integration step's resolution: the first
  /// piece starts at the start point, each segment change passes through the node (the antenna's
  /// corner cut or overshoot at a junction is a lateral matter: the road driven is node to node),
  /// a U-turn turns at the dead end's node, the last piece ends at the current (parked) position.
  /// Consecutive pieces on the same segment in the same direction are merged.
  const std::vector<DrivenPiece>& driven() const { return driven_; }
  double time_s() const { return time_s_; }

 private:
  void step(double h);
  double limit_at_end() const;  // speed allowed at the end of the current segment
  void enter_next();
  Eigen::Vector2d direction(std::size_t k) const;
  double lane_offset(std::size_t k) const;  // lane centre right of the driving direction
  double wander() const;
  /// Along from the segment's from end of route element k at `along` in the driving direction,
  /// clamped to the segment.
  double from_end(std::size_t k, double along) const;
  /// Ends the current piece at the exit node at time t and starts the next element's at its entry.
  void pass_node(double t);
  void moved_to(double t);  // the current piece now ends at along_m_, time t
  double wander_rate() const;
  /// Where the offset paths of route elements k and k+1 meet, along k from its end node
  /// (negative: before the node): offset * tan(turn / 2); 0 for the last element or a U-turn.
  double corner(std::size_t k) const;

  const map::CityMap* map_;
  std::vector<DirectedSegment> route_;
  TrafficOptions options_;
  Random rng_;
  std::size_t index_ = 0;  // current route element
  double along_m_ = 0.0;   // along the current segment in the driving direction
  double speed_mps_ = 0.0;
  double speed_factor_ = 1.0;
  int lane_ = 0;
  double wander_amplitude_m_ = 0.0, wander_wavelength_m_ = 400.0, wander_phase_rad_ = 0.0;
  bool stop_planned_ = false;
  double dwell_left_s_ = 0.0;
  bool parked_ = false;  // end of the route reached
  double distance_m_ = 0.0;
  double time_s_ = 0.0;
  std::vector<DrivenPiece> driven_;
};

}  // namespace urbantoll::sim
