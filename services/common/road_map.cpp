#include "common/road_map.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "tolling/map/roads_geojson.hpp"

namespace urbantoll::service {

std::unique_ptr<map::RoadNetwork> load_road_network(const std::string& path,
                                                    std::shared_ptr<const trench::SectionIndex> sections,
                                                    std::string* summary) {
  std::vector<double> heights;
  map::CityMap city = map::load_roads(path, std::nullopt, &heights);
  if (city.segments.empty()) throw std::runtime_error(path + ": the map has no road segment to drive on");
  const std::size_t segments = city.segments.size(), nodes = city.nodes.size();
  auto network =
      std::make_unique<map::RoadNetwork>(std::move(city), map::RoadNetworkOptions{}, std::move(sections));
  std::size_t with_height = 0;
  for (double h : heights) with_height += std::isfinite(h);
  if (with_height > 0) network->set_segment_heights(heights);
  if (summary)
    *summary = path + ": " + std::to_string(segments) + " road segments, " + std::to_string(nodes) +
               " nodes, " +
               (with_height > 0 ? std::to_string(with_height) + " with a road height"
                                : std::string("road heights learned per vehicle"));
  return network;
}

}  // namespace urbantoll::service
