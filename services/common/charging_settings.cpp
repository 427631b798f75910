#include "common/charging_settings.hpp"

#include <stdexcept>

#include "tolling/tariff/tariff.hpp"
#include "tolling/zones/zone_coverage.hpp"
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

namespace {

std::string quoted_list(const std::vector<std::string>& ids) {
  std::string out;
  for (const auto& id : ids) out += (out.empty() ? "'" : ", '") + id + "'";
  return out;
}

/// At most `max` ids, then how many more.
std::string id_list(const std::vector<std::string>& ids, std::size_t max = 20) {
  std::string out;
  for (std::size_t i = 0; i < ids.size() && i < max; ++i) out += (i == 0 ? "" : ", ") + ids[i];
  if (ids.size() > max) out += ", ... (" + std::to_string(ids.size() - max) + " more)";
  return out.empty() ? "no zone" : out;
}

/// A zone the tariff prices but the zones file lacks would never be charged: refused.
void check_tariff_zones(const zones::ZoneSet& zone_set, const tariff::Tariff& tariff,
                        const ChargingSettings& s) {
  std::vector<std::string> missing;
  for (const auto& id : tariff.zone_ids())
    if (zone_set.find(id) < 0) missing.push_back(id);
  if (missing.empty()) return;
  std::vector<std::string> defined;
  for (const auto& z : zone_set.zones()) defined.push_back(z.id);
  throw std::runtime_error("tariff " + s.tariffs + ": " + (missing.size() == 1 ? "zone " : "zones ") +
                           quoted_list(missing) + (missing.size() == 1 ? " is" : " are") +
                           " not in zones file " + s.zones + " (it defines: " + id_list(defined) + ")");
}

/// The priced zones no road enters: none at all is refused (nothing could be charged), some are
/// warned about.
std::vector<std::string> check_coverage(const zones::ZoneSet& zone_set, const charging::ChargingContext& ctx,
                                        const ChargingSettings& s, const std::string& roads_path) {
  const zones::RoadCoverage c = zones::road_coverage(zone_set, *ctx.zones, ctx.network->map());
  std::vector<std::string> priced;
  std::vector<std::size_t> missed;  // zone indices
  zones::LonLatBox priced_box;
  for (const auto& id : ctx.tariff->zone_ids()) {
    const int z = zone_set.find(id);
    if (z < 0) continue;  // refused by check_tariff_zones before
    const auto zi = static_cast<std::size_t>(z);
    priced.push_back(id);
    priced_box.add(zones::lon_lat_box(zone_set.zones()[zi]));
    if (!c.reached[zi]) missed.push_back(zi);
  }
  if (missed.empty()) return {};
  if (missed.size() == priced.size()) {
    throw std::runtime_error(
        "zones file " + s.zones + " meets no road of " + roads_path + ": the zones the tariff " + s.tariffs +
        " prices (" + id_list(priced) + ") lie in " + priced_box.to_string() + ", the roads in " +
        c.roads_box.to_string() + " (degrees)" +
        (priced_box.intersects(c.roads_box) ? ", the boxes overlap but no road segment runs inside a zone"
                                            : "") +
        "; nothing could be charged");
  }
  std::vector<std::string> warnings;
  for (const std::size_t z : missed)
    warnings.push_back("zones file " + s.zones + ": zone '" + zone_set.zones()[z].id + "' (" +
                       zones::lon_lat_box(zone_set.zones()[z]).to_string() + ") meets no road of " +
                       roads_path + " (" + c.roads_box.to_string() + "): it is never charged");
  return warnings;
}

}  // namespace

std::shared_ptr<const charging::ChargingContext> load_charging(
    const ChargingSettings& s, std::shared_ptr<const map::RoadNetwork> network, const std::string& roads_path,
    std::string* summary, std::vector<std::string>* warnings) {
  check_charging(s, network != nullptr);
  const charging::ChargingOptions options = to_charging_options(s);
  const zones::ZoneSet zone_set = zones::ZoneSet::load(s.zones);
  auto tariff = std::make_shared<const tariff::Tariff>(tariff::Tariff::load(s.tariffs));
  check_tariff_zones(zone_set, *tariff, s);
  auto context = charging::make_charging_context(std::move(network), zone_set, tariff, options);
  const std::vector<std::string> missed = check_coverage(zone_set, *context, s, roads_path);
  if (warnings) warnings->insert(warnings->end(), missed.begin(), missed.end());
  if (summary) {
    *summary = s.zones + ": " + std::to_string(zone_set.zones().size()) + " zones; tariff " + s.tariffs +
               " (" + tariff->currency() + ")";
    if (!warnings)
      for (const auto& w : missed) *summary += "; " + w;
  }
  return context;
}

}  // namespace urbantoll::service
