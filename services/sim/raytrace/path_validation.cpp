#include "sim/raytrace/path_validation.hpp"

#include <array>
#include <cmath>
#include <limits>

#include "sim/raytrace/ray_march.hpp"

namespace urbantoll::sim::raytrace {

namespace {

inline double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

// Where the line from p along d meets the facade's line: distance s along d and segment
// parameter t. False when parallel.
bool meet(const Facade& f, const Eigen::Vector2d& p, const Eigen::Vector2d& d, double& s, double& t) {
  const Eigen::Vector2d e = f.b - f.a;
  const double den = cross2(d, e);
  if (std::abs(den) < 1e-12) return false;
  s = cross2(f.a - p, e) / den;
  t = cross2(f.a - p, d) / den;
  return true;
}

}  // namespace

bool validate_path(const FacadeGrid& grid, const std::vector<Facade>& facades, const PathQuery& q,
                   std::span<const std::int32_t> sequence, double& extra_m) {
  const std::size_t k = sequence.size();
  if (k < 1 || k > 3) return false;
  auto fac = [&](std::size_t j) -> const Facade& { return facades[static_cast<std::size_t>(sequence[j])]; };
  // Images: image[0] is the receiver, image[j + 1] the mirror of image[j] in facade j's line.
  std::array<Eigen::Vector2d, 4> image;
  image[0] = q.rx_en_m;
  for (std::size_t j = 0; j < k; ++j)
    image[j + 1] = image[j] - 2.0 * (image[j] - fac(j).a).dot(fac(j).normal) * fac(j).normal;
  // Reflection points from the sky side.
  std::array<Eigen::Vector2d, 3> point;
  Eigen::Vector2d from = image[k], dir = q.u_h;
  double limit = std::numeric_limits<double>::infinity();
  for (std::size_t j = k; j-- > 0;) {
    double s = 0.0, t = 0.0;
    if (!meet(fac(j), from, dir, s, t)) return false;
    if (!(s > 0.0 && s < limit && t >= 0.0 && t <= 1.0)) return false;
    point[j] = from + s * dir;
    from = point[j];
    const Eigen::Vector2d to_image = image[j] - point[j];
    limit = to_image.norm();
    if (!(limit > 0.0)) return false;
    dir = to_image / limit;
  }
  // Legs from the receiver: front faces, heights, range, nothing in between.
  Ray2 ray;
  ray.origin = q.rx_en_m;
  ray.z0_m = q.rx_up_m;
  ray.tan_el = q.tan_el;
  double travelled_m = 0.0;
  std::int32_t previous = -1;
  for (std::size_t j = 0; j < k; ++j) {
    const Eigen::Vector2d leg = point[j] - ray.origin;
    const double len = leg.norm();
    if (!(len > kSelfHitM)) return false;
    ray.dir = leg / len;
    if (ray.dir.dot(fac(j).normal) >= 0.0) return false;
    if (j > 0 && ray.dir.dot(fac(j - 1).normal) <= 0.0) return false;
    if ((point[j] - q.rx_en_m).norm() > q.max_reflection_distance_m) return false;
    const Hit hit = first_hit(grid, facades, ray, len - kSelfHitM, previous);
    if (hit.facade >= 0 && hit.facade != sequence[j]) return false;
    travelled_m += len;
    if (q.rx_up_m + travelled_m * q.tan_el >= fac(j).height_m) return false;
    ray.origin = point[j];
    ray.z0_m = q.rx_up_m + travelled_m * q.tan_el;
    previous = sequence[j];
  }
  ray.dir = q.u_h;
  if (ray.dir.dot(fac(k - 1).normal) <= 0.0) return false;
  if (first_hit(grid, facades, ray, std::numeric_limits<double>::infinity(), previous).facade >= 0)
    return false;
  extra_m = q.cos_el * (q.rx_en_m - image[k]).dot(q.u_h);
  return true;
}

}  // namespace urbantoll::sim::raytrace
