// What every vehicle's charging shares: the road network, the zones in its frame with their ids,
// the tariff, the options, and the exempt segments (looked up once). Immutable once made.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tolling/charging/charging_options.hpp"
#include "tolling/map/local_frame.hpp"
#include "tolling/map/road_network.hpp"
#include "tolling/tariff/tariff.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::charging {

struct ChargingContext {
  std::shared_ptr<const map::RoadNetwork> network;
  std::shared_ptr<const zones::PlanarZones> zones;  // in the network's map frame
  std::vector<std::string> zone_ids;                // per zone index
  std::shared_ptr<const tariff::Tariff> tariff;
  ChargingOptions options;
  std::vector<bool> exempt_segment;         // per segment key: Tariff::exempt
  map::LocalFrame frame{gnss::Geodetic{}};  // the network's map frame (crossings' lat/lon)
};

/// A context; throws std::invalid_argument for null parts, invalid options or zone_ids whose count
/// differs from the zones'.
std::shared_ptr<const ChargingContext> make_charging_context(std::shared_ptr<const map::RoadNetwork> network,
                                                             std::shared_ptr<const zones::PlanarZones> zones,
                                                             std::vector<std::string> zone_ids,
                                                             std::shared_ptr<const tariff::Tariff> tariff,
                                                             const ChargingOptions& options);
/// The same with the zones of a ZoneSet projected into the network's frame (ids from the set).
std::shared_ptr<const ChargingContext> make_charging_context(std::shared_ptr<const map::RoadNetwork> network,
                                                             const zones::ZoneSet& zones,
                                                             std::shared_ptr<const tariff::Tariff> tariff,
                                                             const ChargingOptions& options);

}  // namespace urbantoll::charging
