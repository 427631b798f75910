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
  wander_m_ = rng_.normal(0.0, options.lateral_wander_sigma_m);
  const std::uint32_t end = exit_node(m, route_[0]);
  stop_planned_ = end < m.segments_at_node.size() && m.segments_at_node[end].size() >= 3 &&
                  rng_.uniform() < options.stop_probability;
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

void VehicleMotion::enter_next() {
  along_m_ -= map_->segments[route_[index_].segment].length_m;
  ++index_;
  const std::uint32_t end = exit_node(*map_, route_[index_]);
  stop_planned_ = end < map_->segments_at_node.size() && map_->segments_at_node[end].size() >= 3 &&
                  rng_.uniform() < options_.stop_probability;
}

void VehicleMotion::step(double h) {
  // Lateral wander: first-order Gauss-Markov.
  const double phi = std::exp(-h / options_.lateral_wander_time_s);
  wander_m_ = phi * wander_m_ + std::sqrt(1.0 - phi * phi) * options_.lateral_wander_sigma_m * rng_.normal();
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
  const double remaining = std::max(0.0, seg.length_m - along_m_);
  const double cruise = cruise_speed_mps(seg.highway) * speed_factor_;
  const double v_end = limit_at_end();
  const double v_allow = std::sqrt(v_end * v_end + 2.0 * options_.deceleration_mps2 * remaining);
  const double desired = std::min(cruise, v_allow);
  if (speed_mps_ < desired) {
    speed_mps_ = std::min(desired, speed_mps_ + options_.acceleration_mps2 * h);
  } else {
    speed_mps_ = std::max(desired, speed_mps_ - 2.0 * options_.deceleration_mps2 * h);
  }
  const bool stopping = v_end == 0.0;
  if (stopping && remaining < 0.5 && speed_mps_ < 1.0) {
    // At the stop line: stand still, then dwell (a planned stop) or park (end of the route).
    distance_m_ += remaining;
    along_m_ = seg.length_m;
    speed_mps_ = 0.0;
    if (index_ + 1 >= route_.size()) {
      parked_ = true;
    } else {
      dwell_left_s_ = rng_.uniform(options_.stop_min_s, options_.stop_max_s);
      enter_next();
    }
    return;
  }
  const double ds = speed_mps_ * h;
  along_m_ += ds;
  distance_m_ += ds;
  while (along_m_ >= map_->segments[route_[index_].segment].length_m) {
    if (index_ + 1 >= route_.size()) {
      along_m_ = map_->segments[route_[index_].segment].length_m;
      speed_mps_ = 0.0;
      parked_ = true;
      break;
    }
    enter_next();
  }
}

void VehicleMotion::advance(double dt_s) {
  if (!(dt_s > 0.0)) return;
  const int n = std::max(1, static_cast<int>(std::ceil(dt_s / options_.step_s - 1e-9)));
  const double h = dt_s / n;
  for (int i = 0; i < n; ++i) step(h);
}

VehicleState VehicleMotion::state() const {
  const DirectedSegment d = route_[index_];
  const auto& seg = map_->segments[d.segment];
  const Eigen::Vector2d dir = direction(index_);
  const Eigen::Vector2d right(dir.y(), -dir.x());
  const Eigen::Vector2d start = map_->nodes[entry_node(*map_, d)].en_m;
  // Right-hand traffic: the lanes of one direction lie right of the centre line (all of the
  // carriageway for a one-way road).
  const int lanes_dir = seg.oneway ? std::max(1, seg.lanes) : std::max(1, seg.lanes / 2);
  const int lane = lane_ % lanes_dir;
  const double width = seg.width_m > 0 ? seg.width_m : 3.5 * std::max(1, seg.lanes);
  double offset = 0.0;
  if (seg.oneway) {
    const double w = width / lanes_dir;
    offset = -width / 2.0 + (lane + 0.5) * w;
  } else {
    const double w = width / (2.0 * lanes_dir);
    offset = (lane + 0.5) * w;
  }
  offset += wander_m_;
  const Eigen::Vector2d p = start + dir * std::min(along_m_, seg.length_m) + right * offset;
  VehicleState s;
  s.enu_m = Eigen::Vector3d(p.x(), p.y(), options_.antenna_height_m);
  s.velocity_enu_mps = Eigen::Vector3d(dir.x() * speed_mps_, dir.y() * speed_mps_, 0.0);
  s.segment = d.segment;
  s.lateral_m = d.forward ? offset : -offset;
  s.speed_mps = speed_mps_;
  s.stopped = speed_mps_ == 0.0;
  return s;
}

}  // namespace urbantoll::sim
