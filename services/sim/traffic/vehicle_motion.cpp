#include "sim/traffic/vehicle_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace urbantoll::sim {

double cruise_speed_mps(const std::string& highway) {
  if (highway == "motorway" || highway == "trunk") return 22.0;
  if (highway == "motorway_link" || highway == "trunk_link") return 15.0;
  if (highway == "primary" || highway == "primary_link") return 14.0;
  if (highway == "secondary" || highway == "secondary_link") return 12.5;
  if (highway == "tertiary" || highway == "tertiary_link") return 11.0;
  if (highway == "residential" || highway == "unclassified") return 8.5;
  if (highway == "living_street" || highway == "service") return 5.0;
  return 12.0;
}

VehicleMotion::VehicleMotion(const map::CityMap& m, std::vector<DirectedSegment> route,
                             const TrafficOptions& options, std::uint64_t seed)
    : map_(&m), route_(std::move(route)), options_(options), rng_(seed) {
  if (route_.empty()) throw std::invalid_argument("vehicle without a route");
  speed_factor_ = rng_.uniform(options.speed_factor_min, options.speed_factor_max);
  along_m_ = rng_.uniform(0.0, 0.25) * m.segments[route_[0].segment].length_m;
  lane_ = static_cast<int>(rng_.below(8));  // reduced to the lanes of each segment
  wander_amplitude_m_ = rng_.uniform(0.0, options.lateral_wander_max_m);
  wander_wavelength_m_ =
      rng_.uniform(options.lateral_wander_wavelength_min_m, options.lateral_wander_wavelength_max_m);
  wander_phase_rad_ = rng_.uniform(0.0, 2.0 * 3.14159265358979323846);
  const std::uint32_t end = exit_node(m, route_[0]);
  stop_planned_ = end < m.segments_at_node.size() && m.segments_at_node[end].size() >= 3 &&
                  rng_.uniform() < options.stop_probability;
  const double a = from_end(0, along_m_);
  driven_.reserve(route_.size());  // at most a piece per route element: no allocation while driving
  driven_.push_back(DrivenPiece{route_[0].segment, route_[0].forward, a, a, 0.0, 0.0});
}

double VehicleMotion::from_end(std::size_t k, double along) const {
  const double len = map_->segments[route_[k].segment].length_m;
  const double a = std::clamp(along, 0.0, len);
  return route_[k].forward ? a : len - a;
}

void VehicleMotion::moved_to(double t) {
  DrivenPiece& p = driven_.back();
  p.to_m = from_end(index_, along_m_);
  p.end_s = t;
}

void VehicleMotion::pass_node(double t) {
  // Called before enter_next: the piece ends at the exit node, the next starts at its entry node
  // (the same node), or continues the last piece when it is the same segment in the same direction.
  DrivenPiece& p = driven_.back();
  p.to_m = from_end(index_, map_->segments[route_[index_].segment].length_m);
  p.end_s = t;
  const DirectedSegment next = route_[index_ + 1];
  if (next.segment == p.segment && next.forward == p.forward) return;
  const double len = map_->segments[next.segment].length_m;
  const double a = next.forward ? 0.0 : len;
  driven_.push_back(DrivenPiece{next.segment, next.forward, a, a, t, t});
}

Eigen::Vector2d VehicleMotion::direction(std::size_t k) const {
  const DirectedSegment d = route_[k];
  const auto& s = map_->segments[d.segment];
  Eigen::Vector2d v = map_->nodes[s.to_node].en_m - map_->nodes[s.from_node].en_m;
  const double n = v.norm();
  if (n > 0) v /= n;
  return d.forward ? v : Eigen::Vector2d(-v);
}

double VehicleMotion::limit_at_end() const {
  if (stop_planned_ || index_ + 1 >= route_.size()) return 0.0;
  const auto& next = map_->segments[route_[index_ + 1].segment];
  double v = cruise_speed_mps(next.highway) * speed_factor_;
  const double cosang = std::clamp(direction(index_).dot(direction(index_ + 1)), -1.0, 1.0);
  if (std::acos(cosang) > options_.turn_angle_rad) v = std::min(v, options_.turn_speed_mps);
  return v;
}

double VehicleMotion::wander() const {
  return wander_amplitude_m_ *
         std::sin(2.0 * 3.14159265358979323846 * distance_m_ / wander_wavelength_m_ + wander_phase_rad_);
}

double VehicleMotion::wander_rate() const {
  // d wander / d t = d wander / d distance * speed.
  const double k = 2.0 * 3.14159265358979323846 / wander_wavelength_m_;
  return wander_amplitude_m_ * k * std::cos(k * distance_m_ + wander_phase_rad_) * speed_mps_;
}

double VehicleMotion::lane_offset(std::size_t k) const {
  const auto& seg = map_->segments[route_[k].segment];
  // Right-hand traffic: the lanes of one direction lie right of the centre line (all of the
  // carriageway for a one-way road).
  const int lanes_dir = seg.oneway ? std::max(1, seg.lanes) : std::max(1, seg.lanes / 2);
  const int lane = lane_ % lanes_dir;
  const double width = seg.width_m > 0 ? seg.width_m : 3.5 * std::max(1, seg.lanes);
  if (seg.oneway) return -width / 2.0 + (lane + 0.5) * width / lanes_dir;
  return (lane + 0.5) * width / (2.0 * lanes_dir);
}

double VehicleMotion::corner(std::size_t k) const {
  if (k + 1 >= route_.size()) return 0.0;
  const Eigen::Vector2d d1 = direction(k), d2 = direction(k + 1);
  const double turn = std::atan2(d1.x() * d2.y() - d1.y() * d2.x(), d1.dot(d2));  // > 0: left
  if (std::abs(turn) > 120.0 * 3.14159265358979323846 / 180.0) return 0.0;
  const double c = (lane_offset(k) + wander()) * std::tan(turn / 2.0);
  // Never cut more than half of either segment.
  const double lim = 0.5 * std::min(map_->segments[route_[k].segment].length_m,
                                    map_->segments[route_[k + 1].segment].length_m);
  return std::clamp(c, -lim, lim);
}

void VehicleMotion::enter_next() {
  // The offset paths meet at `corner` from the node: continue on the next element from the same
  // point (along = -corner), so the antenna's path has no jump at the junction.
  const double c = corner(index_);
  along_m_ -= map_->segments[route_[index_].segment].length_m + 2.0 * c;
  ++index_;
  const std::uint32_t end = exit_node(*map_, route_[index_]);
  stop_planned_ = end < map_->segments_at_node.size() && map_->segments_at_node[end].size() >= 3 &&
                  rng_.uniform() < options_.stop_probability;
}

void VehicleMotion::step(double h) {
  const double t0 = time_s_;
  time_s_ += h;
  if (parked_) return;
  if (dwell_left_s_ > 0.0) {
    dwell_left_s_ -= h;
    if (dwell_left_s_ <= 0.0) {
      dwell_left_s_ = 0.0;
      stop_planned_ = false;
    }
    return;
  }
  const auto& seg = map_->segments[route_[index_].segment];
  const double end_m = seg.length_m + corner(index_);
  const double remaining = std::max(0.0, end_m - along_m_);
  const double cruise = cruise_speed_mps(seg.highway) * speed_factor_;
  const double v_end = limit_at_end();
  const double v_allow = std::sqrt(v_end * v_end + 2.0 * options_.deceleration_mps2 * remaining);
  const double desired = std::min(cruise, v_allow);
  const double v0 = speed_mps_;
  if (speed_mps_ < desired) {
    speed_mps_ = std::min(desired, speed_mps_ + options_.acceleration_mps2 * h);
  } else {
    speed_mps_ = std::max(desired, speed_mps_ - 2.0 * options_.deceleration_mps2 * h);
  }
  // Trapezoidal: positions are exact for the piecewise-constant acceleration, so the velocity
  // (and the Doppler made from it) agrees with the positions.
  const double ds = 0.5 * (v0 + speed_mps_) * h;
  const bool stopping = v_end == 0.0;
  if (stopping && ((remaining < 0.05 && speed_mps_ < 0.5) || ds >= remaining)) {
    // At the stop line: stand still, then dwell (a planned stop) or park (end of the route).
    const double t_stop = ds > remaining && ds > 0.0 ? t0 + h * remaining / ds : time_s_;
    distance_m_ += remaining;
    along_m_ = end_m;
    speed_mps_ = 0.0;
    if (index_ + 1 >= route_.size()) {
      parked_ = true;
      moved_to(t_stop);
    } else {
      dwell_left_s_ = rng_.uniform(options_.stop_min_s, options_.stop_max_s);
      pass_node(t_stop);
      enter_next();
      moved_to(t_stop);
    }
    return;
  }
  along_m_ += ds;
  distance_m_ += ds;
  // When the step crosses the end of the element: at the time its distance gives (the speed is
  // nearly constant within a step).
  const auto crossing_time = [&](double end) {
    return ds > 0.0 ? std::clamp(time_s_ - h * (along_m_ - end) / ds, t0, time_s_) : time_s_;
  };
  while (along_m_ >= map_->segments[route_[index_].segment].length_m + corner(index_)) {
    const double end = map_->segments[route_[index_].segment].length_m + corner(index_);
    if (index_ + 1 >= route_.size()) {
      const double t_park = crossing_time(end);
      along_m_ = map_->segments[route_[index_].segment].length_m;
      speed_mps_ = 0.0;
      parked_ = true;
      moved_to(t_park);
      return;
    }
    pass_node(crossing_time(end));
    enter_next();
  }
  if (ds > 0.0) moved_to(time_s_);
}

void VehicleMotion::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / options_.step_s - 1e-9)));
  const double h = dt_s / n;
  for (int i = 0; i < n; ++i) step(h);
}

VehicleState VehicleMotion::state() const {
  const DirectedSegment d = route_[index_];
  const Eigen::Vector2d dir = direction(index_);
  const Eigen::Vector2d right(dir.y(), -dir.x());
  const Eigen::Vector2d start = map_->nodes[entry_node(*map_, d)].en_m;
  const double offset = lane_offset(index_) + wander();
  const Eigen::Vector2d p = start + dir * along_m_ + right * offset;
  const Eigen::Vector2d v = dir * speed_mps_ + right * wander_rate();
  VehicleState s;
  s.enu_m = Eigen::Vector3d(p.x(), p.y(), options_.antenna_height_m);
  s.velocity_enu_mps = Eigen::Vector3d(v.x(), v.y(), 0.0);
  s.segment = d.segment;
  s.lateral_m = d.forward ? offset : -offset;
  s.speed_mps = speed_mps_;
  s.stopped = speed_mps_ == 0.0;
  return s;
}

}  // namespace urbantoll::sim
