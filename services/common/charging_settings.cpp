#include "common/charging_settings.hpp"

#include <set>
#include <stdexcept>

#include "tolling/tariff/tariff.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::service {

charging::ChargingOptions to_charging_options(const ChargingSettings& s) {
  charging::ChargingOptions o;
  o.trip_silence_s = s.trip_silence_s;
  o.bridge_max_s = s.bridge_max_s;
  o.bridge_max_m = s.bridge_max_m;
  o.max_hpl_m = s.max_hpl_m;
  o.min_road_margin = s.min_road_margin;
  o.min_nsat = s.min_nsat;
  o.min_trench_los = s.min_trench_los;
  if (!charging::parse_evidence_policy(s.degraded, o.degraded_policy))
    throw std::invalid_argument("--degraded must be charge, lower_bound or hold, not '" + s.degraded + "'");
  if (!charging::parse_evidence_policy(s.bridged, o.bridged_policy))
    throw std::invalid_argument("--bridged must be charge, lower_bound or hold, not '" + s.bridged + "'");
  if (!charging::parse_path_method(s.path, o.path_method))
    throw std::invalid_argument("--charge-path must be decoded or fix_steps, not '" + s.path + "'");
  o.route.sigma_m = s.route_sigma_m;
  o.route.beta_m = s.route_beta_m;
  o.route.heading_kappa = s.route_heading_kappa;
  o.certain_margin = s.certain_margin;
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument(why);
  return o;
}

void check_charging(const ChargingSettings& s, bool have_roads) {
  if (s.zones.empty() || s.tariffs.empty())
    throw std::invalid_argument("charging needs both --zones and --tariffs");
  if (!have_roads) throw std::invalid_argument("--zones needs --roads: charges follow the matched road path");
  (void)to_charging_options(s);
}

std::shared_ptr<const charging::ChargingContext> load_charging(
    const ChargingSettings& s, std::shared_ptr<const map::RoadNetwork> network, std::string* summary) {
  check_charging(s, network != nullptr);
  const charging::ChargingOptions options = to_charging_options(s);
  const zones::ZoneSet zone_set = zones::ZoneSet::load(s.zones);
  auto tariff = std::make_shared<const tariff::Tariff>(tariff::Tariff::load(s.tariffs));
  auto context = charging::make_charging_context(std::move(network), zone_set, tariff, options);
  if (summary) {
    std::set<std::string> have;
    for (const auto& z : zone_set.zones()) have.insert(z.id);
    std::string missing;
    for (const auto& id : tariff->zone_ids())
      if (!have.count(id)) missing += (missing.empty() ? "" : ", ") + id;
    *summary = s.zones + ": " + std::to_string(zone_set.zones().size()) + " zones; tariff " + s.tariffs +
               " (" + tariff->currency() + ")";
    if (!missing.empty()) *summary += "; tariff zones not in the zones file (never charged): " + missing;
  }
  return context;
}

}  // namespace urbantoll::service
