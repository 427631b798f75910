// `urbantoll audit`: read-only questions to a charge store (docs/audit.md): charges, totals,
// explain, verify, integrity, report (HTML trip report) and http (the JSON API).
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "audit/audit_http.hpp"
#include "audit/audit_queries.hpp"
#include "audit/trip_report.hpp"
#include "cli/commands.hpp"
#include "common/charges_csv.hpp"
#include "common/road_map.hpp"
#include "tolling/store/store_url.hpp"
#include "tolling/zones/zone_set.hpp"

namespace urbantoll::cli {
namespace {

/// Exit status of `audit verify` when a chain is broken (1 is any other error, 2 CLI11's usage).
constexpr int kExitChainBroken = 3;

struct AuditArgs {
  std::string db;
  std::string vehicle, zone, day, trip;
  std::string format = "table";
  std::string by = "vehicle";
  std::string out;
  std::string roads, zones;
  std::string bind = "127.0.0.1";
  int port = 8088;
};

std::optional<std::string> given(const std::string& s) { return s.empty() ? std::nullopt : std::optional(s); }

/// The store named by --db; a path must name an existing readable file (the audit never creates one).
std::unique_ptr<store::AuditReader> open_db(const std::string& db) {
  if (store::engine_of(db) == store::Engine::Sqlite) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(db, ec)) throw std::runtime_error(db + ": no such database file");
    if (::access(db.c_str(), R_OK) != 0) throw std::runtime_error(db + ": not readable");
  }
  return store::open_reader(db);
}

/// Columns padded to their widest cell, the first row a header.
void print_table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<std::size_t> width;
  for (const auto& r : rows)
    for (std::size_t i = 0; i < r.size(); ++i) {
      if (width.size() <= i) width.push_back(0);
      width[i] = std::max(width[i], r[i].size());
    }
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t i = 0; i < r.size(); ++i)
      line += r[i] + (i + 1 < r.size() ? std::string(width[i] - r[i].size() + 2, ' ') : "");
    std::cout << line << '\n';
  }
}

std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

void check_format(const std::string& format, std::initializer_list<const char*> allowed) {
  for (const char* a : allowed)
    if (format == a) return;
  throw std::invalid_argument("--format " + format + ": not one of the formats of this command");
}

int run_charges(const AuditArgs& a) {
  check_format(a.format, {"csv", "json", "table"});
  const auto reader = open_db(a.db);
  store::ChargeQuery q{given(a.vehicle), given(a.zone), given(a.day), given(a.trip)};
  const audit::ChargeList list = audit::list_charges(*reader, q);
  if (a.format == "csv") {
    service::write_charges_csv(std::cout, list.records);
  } else if (a.format == "json") {
    std::cout << audit::to_json(list).dump(2) << '\n';
  } else {
    std::vector<std::vector<std::string>> rows = {{"vehicle", "zone", "trip", "start", "end", "distance_m",
                                                   "amount", "currency", "evidence", "status", "band"}};
    for (const auto& r : list.records)
      rows.push_back({r.vehicle, r.zone, r.trip, service::iso_utc_ms(r.start_ns),
                      service::iso_utc_ms(r.end_ns), fixed(r.distance_m, 1), std::to_string(r.amount_minor),
                      r.currency, charging::to_string(r.evidence), charging::to_string(r.status), r.band});
    print_table(rows);
  }
  if (list.truncated)
    std::fprintf(stderr, "audit charges: more than %zu records matched; cut\n", list.records.size());
  return 0;
}

int run_totals(const AuditArgs& a) {
  check_format(a.format, {"json", "table"});
  audit::TotalsBy by{};
  if (!audit::parse_totals_by(a.by, by))
    throw std::invalid_argument("--by " + a.by + ": not vehicle, zone or day");
  const auto reader = open_db(a.db);
  const audit::ChargeList list =
      audit::list_charges(*reader, {given(a.vehicle), given(a.zone), given(a.day), given(a.trip)});
  const auto totals = audit::totals(list.records, by);
  if (a.format == "json") {
    std::cout << audit::to_json(std::span<const audit::Total>(totals)).dump(2) << '\n';
  } else {
    std::vector<std::vector<std::string>> rows = {
        {a.by, "currency", "records", "distance_m", "amount_minor"}};
    for (const auto& t : totals)
      rows.push_back({t.key, t.currency, std::to_string(t.records), fixed(t.distance_m, 1),
                      std::to_string(t.amount_minor)});
    print_table(rows);
  }
  return 0;
}

void print_explanation(const audit::TripExplanation& e) {
  std::cout << "vehicle " << e.vehicle << ", trip " << e.trip << ": " << e.charges.size() << " charges, "
            << e.fixes.size() << " fixes" << (e.fixes_truncated ? " (cut)" : "") << "; chain "
            << (e.chain.intact
                    ? "intact"
                    : "BROKEN at " + std::to_string(e.chain.first_bad_index) + ": " + e.chain.reason)
            << '\n';
  for (const auto& c : e.charges) {
    const auto& r = c.record;
    std::cout << "\n"
              << r.zone << " " << r.band << ": " << fixed(r.distance_m, 1) << " m, " << r.amount_minor << ' '
              << r.currency << " (minor), " << charging::to_string(r.evidence) << ", "
              << charging::to_string(r.status) << ", " << service::iso_utc_ms(r.start_ns) << " .. "
              << service::iso_utc_ms(r.end_ns) << ", " << c.fix_count << " fixes, chain index "
              << r.chain_index << '\n';
    if (!c.detail_error.empty()) std::cout << "  unreadable detail: " << c.detail_error << '\n';
    for (const auto& p : c.detail.path)
      std::cout << "  path " << p.segment << " " << fixed(p.from_m, 1) << " .. " << fixed(p.to_m, 1)
                << " m\n";
    for (const auto& x : c.detail.crossings)
      std::cout << "  " << x.kind << " at " << service::iso_utc_ms(x.t_ns) << " (" << fixed(x.lat_deg, 6)
                << ", " << fixed(x.lon_deg, 6) << ")\n";
    if (!c.detail.gaps.empty()) std::cout << "  gaps " << c.detail.gaps.dump() << '\n';
    for (const auto& [name, n] : c.detail.evidence_counts)
      std::cout << "  evidence " << name << ": " << n << '\n';
  }
}

int run_explain(const AuditArgs& a) {
  check_format(a.format, {"json", "text"});
  const auto reader = open_db(a.db);
  const auto e = audit::explain_trip(*reader, a.vehicle, a.trip, given(a.zone));
  if (e.charges.empty())
    throw std::runtime_error("no charge of vehicle " + a.vehicle + " for trip " + a.trip);
  if (a.format == "json")
    std::cout << audit::to_json(e).dump(2) << '\n';
  else
    print_explanation(e);
  return 0;
}

int run_verify(const AuditArgs& a) {
  const auto reader = open_db(a.db);
  const auto verdicts = audit::verify_chains(*reader, given(a.vehicle));
  bool intact = true;
  for (const auto& v : verdicts) {
    if (v.intact) {
      std::printf("%s: intact, %llu records\n", v.vehicle.c_str(),
                  static_cast<unsigned long long>(v.records));
    } else {
      std::printf("%s: BROKEN at index %llu: %s (%llu records)\n", v.vehicle.c_str(),
                  static_cast<unsigned long long>(v.first_bad_index), v.reason.c_str(),
                  static_cast<unsigned long long>(v.records));
      intact = false;
    }
  }
  std::printf("audit verify: %zu chains, %s\n", verdicts.size(), intact ? "all intact" : "broken");
  return intact ? 0 : kExitChainBroken;
}

int run_integrity(const AuditArgs& a) {
  check_format(a.format, {"json", "table"});
  const auto reader = open_db(a.db);
  const auto report = audit::integrity(*reader);
  if (a.format == "json") {
    std::cout << audit::to_json(report).dump(2) << '\n';
    return 0;
  }
  std::vector<std::vector<std::string>> rows = {
      {"zone", "currency", "class", "records", "distance_m", "km share", "amount_minor", "amount share"}};
  for (const auto& g : report.groups)
    for (const auto* shares : {&g.by_evidence, &g.by_status})
      for (const auto& s : *shares)
        rows.push_back({g.zone, g.currency, s.name, std::to_string(s.records), fixed(s.distance_m, 1),
                        fixed(100 * s.distance_share, 1) + " %", std::to_string(s.amount_minor),
                        fixed(100 * s.amount_share, 1) + " %"});
  print_table(rows);
  if (report.truncated)
    std::printf("(the first %llu records only)\n", static_cast<unsigned long long>(report.records));
  return 0;
}

/// The road map and zones a report draws, kept alive while it is used.
struct ReportMaps {
  std::unique_ptr<map::RoadNetwork> roads;
  audit::TripReportInputs inputs;
};

std::unique_ptr<ReportMaps> load_report_maps(const AuditArgs& a) {
  auto maps = std::make_unique<ReportMaps>();
  if (!a.roads.empty()) maps->roads = service::load_road_network(a.roads, nullptr);
  maps->inputs.roads = maps->roads.get();
  if (!a.zones.empty()) maps->inputs.zones = zones::ZoneSet::load(a.zones).zones();
  return maps;
}

int run_report(const AuditArgs& a) {
  const auto maps = load_report_maps(a);
  const auto reader = open_db(a.db);
  const auto e = audit::explain_trip(*reader, a.vehicle, a.trip);
  if (e.charges.empty())
    throw std::runtime_error("no charge of vehicle " + a.vehicle + " for trip " + a.trip);
  const std::string html = audit::render_trip_report(e, maps->inputs);
  std::ofstream out(a.out, std::ios::binary);
  if (!out || !(out << html) || !(out.close(), out)) throw std::runtime_error("cannot write " + a.out);
  std::fprintf(stderr, "audit report: %zu charges, %zu fixes; wrote %s\n", e.charges.size(), e.fixes.size(),
               a.out.c_str());
  return 0;
}

int run_http(const AuditArgs& a) {
  sigset_t set{};
  sigemptyset(&set);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);  // before the server's threads exist: only sigwait sees them
  const auto maps = load_report_maps(a);
  const auto reader = open_db(a.db);
  audit::AuditHttpOptions options;
  options.bind = a.bind;
  options.port = a.port;
  audit::AuditHttpServer server(*reader, options, maps->inputs);
  std::fprintf(stderr, "audit http: serving %s on http://%s:%d/v1/ (GET only)\n", a.db.c_str(),
               a.bind.c_str(), server.port());
  int sig = 0;
  sigwait(&set, &sig);
  std::fprintf(stderr, "audit http: stopping (%s)\n", sig == SIGINT ? "SIGINT" : "SIGTERM");
  return 0;
}

CLI::App* sub(CLI::App& audit, const char* name, const char* what, AuditArgs& a) {
  CLI::App* s = audit.add_subcommand(name, what);
  s->add_option("--db", a.db, "The store: a SQLite file or a postgresql:// URL")->required();
  return s;
}

void filters(CLI::App* s, AuditArgs& a) {
  s->add_option("--vehicle", a.vehicle, "Only this vehicle");
  s->add_option("--zone", a.zone, "Only this zone id");
  s->add_option("--day", a.day, "Only charges starting on this UTC day, YYYY-MM-DD");
  s->add_option("--trip", a.trip, "Only this trip id");
}

void report_maps(CLI::App* s, AuditArgs& a) {
  s->add_option("--roads", a.roads, "Road map drawn in the report: OpenStreetMap file or roads GeoJSON")
      ->check(CLI::ExistingFile);
  s->add_option("--zones", a.zones, "Zones file drawn in the report (GeoJSON or Berlin LEZ list)")
      ->check(CLI::ExistingFile);
}

}  // namespace

std::function<int()> add_audit_command(CLI::App& app) {
  CLI::App* audit = app.add_subcommand("audit", "Read-only audit of the charges (docs/audit.md)");
  audit->require_subcommand(1);
  auto a = std::make_shared<AuditArgs>();
  auto runners = std::make_shared<std::map<std::string, std::function<int()>>>();

  CLI::App* s = sub(*audit, "charges", "List charges (csv: the charges.csv columns)", *a);
  filters(s, *a);
  s->add_option("--format", a->format, "csv, json or table")->capture_default_str();
  (*runners)["charges"] = [a] { return run_charges(*a); };

  s = sub(*audit, "totals", "Sum charges per vehicle, zone or UTC day", *a);
  filters(s, *a);
  s->add_option("--by", a->by, "vehicle, zone or day")->capture_default_str();
  s->add_option("--format", a->format, "json or table")->capture_default_str();
  (*runners)["totals"] = [a] { return run_totals(*a); };

  s = sub(*audit, "explain", "A trip's charges with their fixes, path, crossings and evidence", *a);
  s->add_option("--vehicle", a->vehicle, "The vehicle")->required();
  s->add_option("--trip", a->trip, "The trip id")->required();
  s->add_option("--zone", a->zone, "Only this zone's charges");
  s->add_option("--format", a->format, "json or text")->default_str("text");
  (*runners)["explain"] = [a, s] {
    if (s->count("--format") == 0) a->format = "text";
    return run_explain(*a);
  };

  s = sub(*audit, "verify", "Verify the hash chains (exit 3 when one is broken)", *a);
  s->add_option("--vehicle", a->vehicle, "Only this vehicle's chain");
  (*runners)["verify"] = [a] { return run_verify(*a); };

  s = sub(*audit, "integrity", "Shares of charged km and amount per evidence class and status, per zone", *a);
  s->add_option("--format", a->format, "json or table")->capture_default_str();
  (*runners)["integrity"] = [a] { return run_integrity(*a); };

  s = sub(*audit, "report", "Write a trip's self-contained HTML report", *a);
  s->add_option("--vehicle", a->vehicle, "The vehicle")->required();
  s->add_option("--trip", a->trip, "The trip id")->required();
  s->add_option("--out", a->out, "HTML file to write")->required();
  report_maps(s, *a);
  (*runners)["report"] = [a] { return run_report(*a); };

  s = sub(*audit, "http", "Serve the read-only JSON API until SIGINT/SIGTERM", *a);
  s->add_option("--port", a->port, "TCP port (0: any free port, printed)")->capture_default_str();
  s->add_option("--bind", a->bind, "Address to listen on")->capture_default_str();
  report_maps(s, *a);
  (*runners)["http"] = [a] { return run_http(*a); };

  return [audit, runners] {
    for (const auto* chosen : audit->get_subcommands()) return runners->at(chosen->get_name())();
    return 1;  // unreachable: require_subcommand(1)
  };
}

}  // namespace urbantoll::cli
