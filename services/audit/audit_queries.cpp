#include "audit/audit_queries.hpp"

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "common/charges_csv.hpp"

namespace urbantoll::audit {
namespace {

using charging::ChargeRecord;
using nlohmann::json;

/// Ids come from the field (vehicles) or from the charging (zones, trips); 256 bytes is far above
/// any of them and keeps a hostile query small.
constexpr std::size_t kMaxIdBytes = 256;

constexpr std::array kEvidence = {charging::Evidence::Good, charging::Evidence::Degraded,
                                  charging::Evidence::Bridged, charging::Evidence::Entry};
constexpr std::array kStatus = {charging::ChargeStatus::Charged, charging::ChargeStatus::LowerBound,
                                charging::ChargeStatus::Held, charging::ChargeStatus::Capped};

std::string check_id(const char* name, const std::optional<std::string>& id) {
  if (!id) return {};
  if (id->empty()) return std::string(name) + ": empty";
  if (id->size() > kMaxIdBytes) return std::string(name) + ": longer than 256 bytes";
  for (const unsigned char ch : *id)
    if (ch < 0x20 || ch == 0x7f) return std::string(name) + ": holds a control character";
  return {};
}

bool is_leap(int y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

std::string check_day(const std::optional<std::string>& day) {
  if (!day) return {};
  const std::string& d = *day;
  const auto digits = [&](std::size_t from, std::size_t n) {
    return std::all_of(d.begin() + static_cast<long>(from), d.begin() + static_cast<long>(from + n),
                       [](char c) { return c >= '0' && c <= '9'; });
  };
  if (d.size() != 10 || d[4] != '-' || d[7] != '-' || !digits(0, 4) || !digits(5, 2) || !digits(8, 2))
    return "day: '" + d.substr(0, 32) + "' is not YYYY-MM-DD";
  const int y = std::stoi(d.substr(0, 4)), m = std::stoi(d.substr(5, 2)), dd = std::stoi(d.substr(8, 2));
  static constexpr std::array<int, 12> kDays = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  if (m < 1 || m > 12) return "day: month " + std::to_string(m) + " out of 1..12";
  const int last = kDays[static_cast<std::size_t>(m - 1)] + (m == 2 && is_leap(y) ? 1 : 0);
  if (dd < 1 || dd > last) return "day: " + d + " is not a calendar date";
  return {};
}

template <typename Enum, std::size_t N>
std::vector<Share> shares(const std::array<Enum, N>& names, const std::map<std::string, Share>& found,
                          const IntegrityGroup& group) {
  std::vector<Share> out;
  for (const Enum e : names) {
    Share s;
    s.name = charging::to_string(e);
    if (const auto it = found.find(s.name); it != found.end()) {
      s.records = it->second.records;
      s.distance_m = it->second.distance_m;
      s.amount_minor = it->second.amount_minor;
    }
    s.distance_share = group.distance_m > 0.0 ? s.distance_m / group.distance_m : 0.0;
    s.amount_share = group.amount_minor != 0
                         ? static_cast<double>(s.amount_minor) / static_cast<double>(group.amount_minor)
                         : 0.0;
    out.push_back(std::move(s));
  }
  return out;
}

struct GroupSums {
  IntegrityGroup group;
  std::map<std::string, Share> evidence, status;
};

void add_to(GroupSums& g, const ChargeRecord& r) {
  for (auto* s : {&g.evidence[charging::to_string(r.evidence)], &g.status[charging::to_string(r.status)]}) {
    s->records += 1;
    s->distance_m += r.distance_m;
    s->amount_minor += r.amount_minor;
  }
  g.group.records += 1;
  g.group.distance_m += r.distance_m;
  g.group.amount_minor += r.amount_minor;
}

json share_json(const std::vector<Share>& shares) {
  json out = json::object();
  for (const auto& s : shares)
    out[s.name] = {{"records", s.records},
                   {"distance_m", s.distance_m},
                   {"amount_minor", s.amount_minor},
                   {"distance_share", s.distance_share},
                   {"amount_share", s.amount_share}};
  return out;
}

}  // namespace

std::string QueryLimits::validate() const {
  if (max_charges == 0) return "max_charges must be positive";
  if (max_fixes == 0) return "max_fixes must be positive";
  return {};
}

std::string validate_query(const store::ChargeQuery& q) {
  for (const auto& why :
       {check_id("vehicle", q.vehicle), check_id("zone", q.zone), check_id("trip", q.trip), check_day(q.day)})
    if (!why.empty()) return why;
  return {};
}

ChargeList list_charges(const store::AuditReader& reader, store::ChargeQuery query,
                        const QueryLimits& limits) {
  if (const std::string why = validate_query(query); !why.empty()) throw std::invalid_argument(why);
  query.limit = limits.max_charges + 1;  // one more tells whether there were more
  ChargeList list;
  list.records = reader.charges(query);
  if (list.records.size() > limits.max_charges) {
    list.records.resize(limits.max_charges);
    list.truncated = true;
  }
  return list;
}

bool parse_totals_by(const std::string& name, TotalsBy& out) {
  static const std::map<std::string, TotalsBy> kNames = {
      {"vehicle", TotalsBy::Vehicle}, {"zone", TotalsBy::Zone}, {"day", TotalsBy::Day}};
  const auto it = kNames.find(name);
  if (it == kNames.end()) return false;
  out = it->second;
  return true;
}

std::vector<Total> totals(std::span<const ChargeRecord> records, TotalsBy by) {
  std::map<std::pair<std::string, std::string>, Total> sums;
  for (const auto& r : records) {
    const std::string key = by == TotalsBy::Vehicle ? r.vehicle
                            : by == TotalsBy::Zone  ? r.zone
                                                    : service::utc_day(r.start_ns);
    Total& t = sums[{key, r.currency}];
    t.key = key;
    t.currency = r.currency;
    t.records += 1;
    t.distance_m += r.distance_m;
    t.amount_minor += r.amount_minor;
  }
  std::vector<Total> out;
  for (auto& [key, t] : sums) out.push_back(std::move(t));
  return out;
}

TripExplanation explain_trip(const store::AuditReader& reader, const std::string& vehicle,
                             const std::string& trip, const std::optional<std::string>& zone,
                             const QueryLimits& limits) {
  store::ChargeQuery q;
  q.vehicle = vehicle;
  q.trip = trip;
  q.zone = zone;
  const ChargeList list = list_charges(reader, q, limits);
  TripExplanation e;
  e.vehicle = vehicle;
  e.trip = trip;
  e.chain = reader.verify_chain(vehicle);
  if (list.records.empty()) return e;
  std::int64_t start_ns = list.records.front().start_ns, end_ns = list.records.front().end_ns;
  for (const auto& r : list.records) {
    start_ns = std::min(start_ns, r.start_ns);
    end_ns = std::max(end_ns, r.end_ns);
  }
  e.fixes = reader.fixes(vehicle, start_ns, end_ns);
  if (e.fixes.size() > limits.max_fixes) {
    e.fixes.resize(limits.max_fixes);
    e.fixes_truncated = true;
  }
  const auto at_or_after = [&](std::int64_t t) {
    return static_cast<std::size_t>(
        std::lower_bound(e.fixes.begin(), e.fixes.end(), t,
                         [](const store::FixRecord& f, std::int64_t v) { return f.time_ns < v; }) -
        e.fixes.begin());
  };
  for (const auto& r : list.records) {
    ChargeExplanation c;
    c.record = r;
    try {
      c.detail = parse_charge_detail(r.detail_json);
    } catch (const DetailError& err) {
      c.detail_error = err.what();
    }
    c.first_fix = at_or_after(r.start_ns);
    c.fix_count = at_or_after(r.end_ns + 1) - c.first_fix;
    e.charges.push_back(std::move(c));
  }
  std::stable_sort(e.charges.begin(), e.charges.end(), [](const auto& a, const auto& b) {
    return std::tie(a.record.start_ns, a.record.zone) < std::tie(b.record.start_ns, b.record.zone);
  });
  return e;
}

std::vector<store::ChainVerdict> verify_chains(const store::AuditReader& reader,
                                               const std::optional<std::string>& vehicle) {
  if (vehicle) {
    if (const std::string why = check_id("vehicle", vehicle); !why.empty()) throw std::invalid_argument(why);
    return {reader.verify_chain(*vehicle)};
  }
  std::vector<store::ChainVerdict> out;
  for (const auto& v : reader.vehicles()) out.push_back(reader.verify_chain(v));
  return out;
}

IntegrityReport integrity(std::span<const ChargeRecord> records, bool truncated) {
  std::map<std::pair<std::string, std::string>, GroupSums> per_zone, all_zones;
  for (const auto& r : records) {
    GroupSums& z = per_zone[{r.zone, r.currency}];
    z.group.zone = r.zone;
    z.group.currency = r.currency;
    add_to(z, r);
    GroupSums& a = all_zones[{"*", r.currency}];
    a.group.zone = "*";
    a.group.currency = r.currency;
    add_to(a, r);
  }
  IntegrityReport report;
  report.records = records.size();
  report.truncated = truncated;
  for (auto* groups : {&per_zone, &all_zones}) {
    for (auto& [key, sums] : *groups) {
      sums.group.by_evidence = shares(kEvidence, sums.evidence, sums.group);
      sums.group.by_status = shares(kStatus, sums.status, sums.group);
      report.groups.push_back(std::move(sums.group));
    }
  }
  return report;
}

IntegrityReport integrity(const store::AuditReader& reader, const QueryLimits& limits) {
  const ChargeList list = list_charges(reader, {}, limits);
  return integrity(list.records, list.truncated);
}

json to_json(const ChargeRecord& r) {
  json detail = json::parse(r.detail_json.empty() ? std::string("{}") : r.detail_json, nullptr, false);
  if (detail.is_discarded()) detail = r.detail_json;  // kept as text: the audit shows what is stored
  return {{"vehicle", r.vehicle},
          {"zone", r.zone},
          {"trip", r.trip},
          {"start_ns", r.start_ns},
          {"end_ns", r.end_ns},
          {"start", service::iso_utc_ms(r.start_ns)},
          {"end", service::iso_utc_ms(r.end_ns)},
          {"distance_m", r.distance_m},
          {"amount_minor", r.amount_minor},
          {"currency", r.currency},
          {"evidence", charging::to_string(r.evidence)},
          {"status", charging::to_string(r.status)},
          {"band", r.band},
          {"vehicle_class", r.vehicle_class},
          {"detail", detail},
          {"chain_index", r.chain_index},
          {"prev_hash", r.prev_hash},
          {"hash", r.hash}};
}

json to_json(const ChargeList& list) {
  json records = json::array();
  for (const auto& r : list.records) records.push_back(to_json(r));
  return {{"count", list.records.size()}, {"truncated", list.truncated}, {"charges", records}};
}

json to_json(std::span<const Total> totals) {
  json out = json::array();
  for (const auto& t : totals)
    out.push_back({{"key", t.key},
                   {"currency", t.currency},
                   {"records", t.records},
                   {"distance_m", t.distance_m},
                   {"amount_minor", t.amount_minor}});
  return out;
}

json to_json(const store::FixRecord& f) {
  return {{"time_ns", f.time_ns},
          {"time", service::iso_utc_ms(f.time_ns)},
          {"lat", f.lat},
          {"lon", f.lon},
          {"h", f.h},
          {"status", f.status},
          {"mode", f.mode},
          {"hpl", f.hpl},
          {"vpl", f.vpl},
          {"nsat", f.nsat},
          {"road", f.road},
          {"segment", f.segment},
          {"along_m", f.along_m},
          {"lateral_m", f.lateral_m},
          {"road_margin", f.road_margin}};
}

json to_json(const store::ChainVerdict& v) {
  return {{"vehicle", v.vehicle},
          {"records", v.records},
          {"intact", v.intact},
          {"first_bad_index", v.first_bad_index},
          {"reason", v.reason}};
}

json to_json(std::span<const store::ChainVerdict> verdicts) {
  json chains = json::array();
  bool intact = true;
  for (const auto& v : verdicts) {
    chains.push_back(to_json(v));
    intact = intact && v.intact;
  }
  return {{"intact", intact}, {"chains", chains}};
}

json to_json(const TripExplanation& e) {
  json charges = json::array(), fixes = json::array();
  for (const auto& c : e.charges) {
    json one = to_json(c.record);
    one["detail"] = to_json(c.detail);
    one["detail_error"] = c.detail_error;
    one["fixes"] = {{"first", c.first_fix}, {"count", c.fix_count}};
    charges.push_back(std::move(one));
  }
  for (const auto& f : e.fixes) fixes.push_back(to_json(f));
  return {{"vehicle", e.vehicle},
          {"trip", e.trip},
          {"charges", charges},
          {"fixes", fixes},
          {"fixes_truncated", e.fixes_truncated},
          {"chain", to_json(e.chain)}};
}

json to_json(const IntegrityReport& report) {
  json groups = json::array();
  for (const auto& g : report.groups)
    groups.push_back({{"zone", g.zone},
                      {"currency", g.currency},
                      {"records", g.records},
                      {"distance_m", g.distance_m},
                      {"amount_minor", g.amount_minor},
                      {"by_evidence", share_json(g.by_evidence)},
                      {"by_status", share_json(g.by_status)}});
  return {{"records", report.records}, {"truncated", report.truncated}, {"groups", groups}};
}

}  // namespace urbantoll::audit
