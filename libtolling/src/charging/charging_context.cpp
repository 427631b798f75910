// The shared charging context: validated once, exempt segments looked up once.
#include "tolling/charging/charging_context.hpp"

#include <stdexcept>

namespace urbantoll::charging {

std::shared_ptr<const ChargingContext> make_charging_context(std::shared_ptr<const map::RoadNetwork> network,
                                                             std::shared_ptr<const zones::PlanarZones> zones,
                                                             std::vector<std::string> zone_ids,
                                                             std::shared_ptr<const tariff::Tariff> tariff,
                                                             const ChargingOptions& options) {
  if (!network || !zones || !tariff)
    throw std::invalid_argument("charging: network, zones and tariff are required");
  if (zone_ids.size() != zones->size())
    throw std::invalid_argument("charging: " + std::to_string(zone_ids.size()) + " zone ids for " +
                                std::to_string(zones->size()) + " zones");
  if (const std::string e = options.validate(); !e.empty()) throw std::invalid_argument("charging: " + e);
  auto ctx = std::make_shared<ChargingContext>();
  ctx->frame = map::LocalFrame(network->map().origin);
  ctx->exempt_segment.reserve(network->map().segments.size());
  for (const map::RoadSegment& s : network->map().segments) ctx->exempt_segment.push_back(tariff->exempt(s));
  ctx->network = std::move(network);
  ctx->zones = std::move(zones);
  ctx->zone_ids = std::move(zone_ids);
  ctx->tariff = std::move(tariff);
  ctx->options = options;
  return ctx;
}

std::shared_ptr<const ChargingContext> make_charging_context(std::shared_ptr<const map::RoadNetwork> network,
                                                             const zones::ZoneSet& zones,
                                                             std::shared_ptr<const tariff::Tariff> tariff,
                                                             const ChargingOptions& options) {
  if (!network) throw std::invalid_argument("charging: network is required");
  std::vector<std::string> ids;
  for (const zones::Zone& z : zones.zones()) ids.push_back(z.id);
  auto planar = zones.in_frame(map::LocalFrame(network->map().origin));
  return make_charging_context(std::move(network), std::move(planar), std::move(ids), std::move(tariff),
                               options);
}

}  // namespace urbantoll::charging
