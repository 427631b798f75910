#include "sim/raytrace/facade_graph.hpp"

#include <algorithm>
#include <cmath>

namespace urbantoll::sim::raytrace {

namespace {

inline double cross2(const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
  return u.x() * v.y() - u.y() * v.x();
}

double segment_distance(const Facade& f, const Facade& g) {
  const Eigen::Vector2d e = f.b - f.a, h = g.b - g.a;
  const double s0 = cross2(e, g.a - f.a), s1 = cross2(e, g.b - f.a);
  const double s2 = cross2(h, f.a - g.a), s3 = cross2(h, f.b - g.a);
  if (((s0 <= 0.0 && s1 >= 0.0) || (s0 >= 0.0 && s1 <= 0.0)) &&
      ((s2 <= 0.0 && s3 >= 0.0) || (s2 >= 0.0 && s3 <= 0.0)))
    return 0.0;  // the segments cross or touch
  return std::min({distance_to_segment(f, g.a), distance_to_segment(f, g.b), distance_to_segment(g, f.a),
                   distance_to_segment(g, f.b)});
}

}  // namespace

FacadeGraph build_facade_graph(const std::vector<Facade>& facades, double max_span_m) {
  FacadeGraph graph;
  graph.start.reserve(facades.size() + 1);
  graph.start.push_back(0);
  for (std::size_t i = 0; i < facades.size(); ++i) {
    const Facade& f = facades[i];
    const Eigen::Vector2d lo = f.a.cwiseMin(f.b).array() - max_span_m;
    const Eigen::Vector2d hi = f.a.cwiseMax(f.b).array() + max_span_m;
    for (std::size_t j = 0; j < facades.size(); ++j) {
      if (j == i) continue;
      const Facade& g = facades[j];
      if (std::max(g.a.x(), g.b.x()) < lo.x() || std::min(g.a.x(), g.b.x()) > hi.x() ||
          std::max(g.a.y(), g.b.y()) < lo.y() || std::min(g.a.y(), g.b.y()) > hi.y())
        continue;
      if (std::max(f.normal.dot(g.a - f.a), f.normal.dot(g.b - f.a)) <= 0.0) continue;
      if (std::max(g.normal.dot(f.a - g.a), g.normal.dot(f.b - g.a)) <= 0.0) continue;
      if (segment_distance(f, g) > max_span_m) continue;
      graph.next.push_back(static_cast<std::int32_t>(j));
    }
    graph.start.push_back(static_cast<std::uint32_t>(graph.next.size()));
  }
  return graph;
}

}  // namespace urbantoll::sim::raytrace
