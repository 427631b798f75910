// The audit's query layer and charges.csv over the in-memory sample (tests/support/audit_sample.hpp).
#include "audit/audit_queries.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "audit/charge_detail.hpp"
#include "audit_sample.hpp"
#include "common/charges_csv.hpp"

namespace urbantoll {
namespace {

using test::AuditSample;
using test::fill_sample;

constexpr std::int64_t kSecond = 1000000000;

TEST(ChargesCsv, IsoUtcFromGpsNanosecondsThroughLeapSeconds) {
  EXPECT_EQ(service::iso_utc_ms(0), "1980-01-06T00:00:00.000Z");  // no leap second yet
  // UTC 2017-01-01T00:00:00 is GPS + 18 s; counted here from the calendar, not from libgnss.
  const std::int64_t days = gnss::days_from_civil(2017, 1, 1) - gnss::days_from_civil(1980, 1, 6);
  const std::int64_t at_ns = (days * 86400 + 18) * kSecond;
  EXPECT_EQ(service::iso_utc_ms(at_ns), "2017-01-01T00:00:00.000Z");
  EXPECT_EQ(service::iso_utc_ms(at_ns + 250999999), "2017-01-01T00:00:00.250Z");    // truncated
  EXPECT_EQ(service::iso_utc_ms(at_ns - 2 * kSecond), "2016-12-31T23:59:59.000Z");  // 17 s before
  EXPECT_EQ(service::iso_utc_ms(-1), "1980-01-05T23:59:59.999Z");
  EXPECT_EQ(service::utc_day(at_ns - 2 * kSecond), "2016-12-31");
}

TEST(ChargesCsv, HeaderColumnsAndQuoting) {
  charging::ChargeRecord r;
  r.vehicle = "van,\"7\"";
  r.zone = "ccz";
  r.trip = "2026-03-02T08:15:00Z";
  r.start_ns = test::gps_ns_of_utc(2026, 3, 2, 8, 15, 0);
  r.end_ns = r.start_ns + 1500 * 1000000LL;
  r.distance_m = 1234.56789;
  r.amount_minor = 250;
  r.currency = "GBP";
  r.evidence = charging::Evidence::Bridged;
  std::ostringstream out;
  const charging::ChargeRecord records[] = {r};
  service::write_charges_csv(out, records);
  EXPECT_EQ(out.str(),
            "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence\n"
            "\"van,\"\"7\"\"\",ccz,2026-03-02T08:15:00Z,2026-03-02T08:15:00.000Z,2026-03-02T08:15:01.500Z,"
            "1234.568,250,GBP,bridged\n");
}

TEST(AuditQueries, ValidateNamesTheBadParameter) {
  store::ChargeQuery q;
  EXPECT_EQ(audit::validate_query(q), "");
  q.day = "2024-02-29";
  EXPECT_EQ(audit::validate_query(q), "");  // leap day
  for (const char* bad : {"2026-02-29", "2026-13-01", "2026-00-10", "2026-1-01", "yesterday", "2026-04-31"}) {
    q.day = bad;
    EXPECT_EQ(audit::validate_query(q).rfind("day: ", 0), 0u) << bad << ": " << audit::validate_query(q);
  }
  q.day.reset();
  q.vehicle = std::string("car\n1");
  EXPECT_EQ(audit::validate_query(q), "vehicle: holds a control character");
  q.vehicle = std::string(257, 'x');
  EXPECT_EQ(audit::validate_query(q), "vehicle: longer than 256 bytes");
  q.vehicle.reset();
  q.zone = "";
  EXPECT_EQ(audit::validate_query(q), "zone: empty");
  AuditSample s;
  fill_sample(s);
  EXPECT_THROW(audit::list_charges(s.reader, q), std::invalid_argument);
  EXPECT_EQ(s.reader.charge_queries(), 0u);  // refused before the store is asked
}

TEST(AuditQueries, FiltersAndTruncation) {
  AuditSample s;
  fill_sample(s);
  EXPECT_EQ(audit::list_charges(s.reader, {}).records.size(), 3u);
  store::ChargeQuery by_day;
  by_day.day = "2026-03-03";
  const auto day = audit::list_charges(s.reader, by_day);
  ASSERT_EQ(day.records.size(), 1u);
  EXPECT_EQ(day.records[0].vehicle, "van-7");
  audit::QueryLimits two;
  two.max_charges = 2;
  const auto cut = audit::list_charges(s.reader, {}, two);
  EXPECT_EQ(cut.records.size(), 2u);
  EXPECT_TRUE(cut.truncated);
  EXPECT_EQ(s.reader.last_query().limit, 3u);  // one more than the limit: tells whether more exist
  two.max_charges = 3;
  EXPECT_FALSE(audit::list_charges(s.reader, {}, two).truncated);
  const auto json = audit::to_json(cut);
  EXPECT_EQ(json["count"], 2);
  EXPECT_EQ(json["charges"][0]["evidence"], "good");
  EXPECT_EQ(json["charges"][0]["start"], "2026-03-02T08:15:05.000Z");
  EXPECT_EQ(json["charges"][0]["detail"]["path"][0]["segment"], "w1:0");
}

TEST(AuditQueries, TotalsPerVehicleZoneAndDay) {
  AuditSample s;
  fill_sample(s);
  const auto all = audit::list_charges(s.reader, {}).records;
  const auto by_vehicle = audit::totals(all, audit::TotalsBy::Vehicle);
  ASSERT_EQ(by_vehicle.size(), 2u);
  EXPECT_EQ(by_vehicle[0].key, "car-1");
  EXPECT_EQ(by_vehicle[0].records, 2u);
  EXPECT_DOUBLE_EQ(by_vehicle[0].distance_m, 160.0);
  EXPECT_EQ(by_vehicle[0].amount_minor, 200);
  EXPECT_EQ(by_vehicle[1].currency, "EUR");
  const auto by_day = audit::totals(all, audit::TotalsBy::Day);
  ASSERT_EQ(by_day.size(), 2u);
  EXPECT_EQ(by_day[0].key, "2026-03-02");
  EXPECT_EQ(by_day[1].key, "2026-03-03");
  audit::TotalsBy by{};
  EXPECT_TRUE(audit::parse_totals_by("zone", by));
  EXPECT_EQ(by, audit::TotalsBy::Zone);
  EXPECT_FALSE(audit::parse_totals_by("week", by));
}

TEST(AuditQueries, ExplainCountsEachChargesFixes) {
  AuditSample s;
  fill_sample(s);
  const auto e = audit::explain_trip(s.reader, "car-1", s.trip_car1);
  ASSERT_EQ(e.charges.size(), 2u);
  EXPECT_EQ(e.fixes.size(), 25u);  // fixes 5..29: the span of its charges
  // Brute force: the fixes whose time lies in each charge's [start, end].
  for (const auto& c : e.charges) {
    std::size_t n = 0;
    for (const auto& f : e.fixes) n += f.time_ns >= c.record.start_ns && f.time_ns <= c.record.end_ns;
    EXPECT_EQ(c.fix_count, n);
    EXPECT_EQ(e.fixes[c.first_fix].time_ns, c.record.start_ns);
    EXPECT_TRUE(c.detail_error.empty()) << c.detail_error;
  }
  EXPECT_EQ(e.charges[1].detail.evidence_counts.at("protection_level"), 3);
  EXPECT_EQ(e.charges[1].detail.crossings.at(0).kind, "exit");
  EXPECT_TRUE(e.chain.intact);
  EXPECT_EQ(e.chain.records, 2u);
  EXPECT_TRUE(audit::explain_trip(s.reader, "car-1", s.trip_car1, std::string("lez")).charges.empty());
  audit::QueryLimits few;
  few.max_fixes = 7;
  const auto cut = audit::explain_trip(s.reader, "car-1", s.trip_car1, std::nullopt, few);
  EXPECT_TRUE(cut.fixes_truncated);
  EXPECT_EQ(cut.fixes.size(), 7u);
  EXPECT_EQ(cut.charges[1].fix_count, 0u);  // its fixes were cut
  const auto json = audit::to_json(e);
  EXPECT_EQ(json["charges"][1]["fixes"]["count"], 10);
  EXPECT_EQ(json["fixes"].size(), 25u);
}

TEST(AuditQueries, UnreadableDetailIsReportedNotThrown) {
  test::MemoryAuditReader reader;
  charging::ChargeRecord r;
  r.vehicle = "v";
  r.trip = "t";
  r.detail_json = R"({"path": [{"segment": "a", "from_m": 0, "to_m": "far"}]})";
  reader.add(r);
  const auto e = audit::explain_trip(reader, "v", "t");
  ASSERT_EQ(e.charges.size(), 1u);
  EXPECT_EQ(e.charges[0].detail_error, "detail_json /path/0/to_m: not a number");
}

TEST(ChargeDetail, LocatedErrors) {
  const auto error_of = [](const std::string& text) {
    try {
      audit::parse_charge_detail(text);
    } catch (const audit::DetailError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(error_of("{"), "detail_json /: not JSON");
  EXPECT_EQ(error_of("[]"), "detail_json /: not an object");
  EXPECT_EQ(error_of(R"({"path": {}})"), "detail_json /path: not an array");
  EXPECT_EQ(error_of(R"({"crossings": [{"kind": "in", "t_ns": 1, "lat": 0, "lon": 0}]})"),
            "detail_json /crossings/0/kind: neither \"enter\" nor \"exit\"");
  EXPECT_EQ(error_of(R"({"crossings": [{"kind": "exit", "t_ns": 1.5, "lat": 0, "lon": 0}]})"),
            "detail_json /crossings/0/t_ns: not an integer");
  EXPECT_EQ(error_of(R"({"crossings": [{"kind": "exit", "t_ns": 1, "lat": 91, "lon": 0}]})"),
            "detail_json /crossings/0: latitude/longitude out of range");
  EXPECT_EQ(error_of(R"({"evidence": {"hpl": "x"}})"), "detail_json /evidence/hpl: not an integer");
  EXPECT_EQ(error_of(R"({"path": [{"from_m": 0, "to_m": 1}]})"), "detail_json /path/0/segment: missing");
  EXPECT_EQ(error_of(""), "accepted");
  EXPECT_EQ(error_of(R"({"future": 1, "gaps": [{"from_ns": 1}]})"), "accepted");
}

TEST(AuditQueries, VerifyChains) {
  AuditSample s;
  fill_sample(s);
  auto all = audit::verify_chains(s.reader);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_TRUE(all[0].intact && all[1].intact);
  s.reader.break_chain("van-7", 1, "hash mismatch");
  all = audit::verify_chains(s.reader);
  EXPECT_FALSE(all[1].intact);
  const auto json = audit::to_json(std::span<const store::ChainVerdict>(all));
  EXPECT_EQ(json["intact"], false);
  EXPECT_EQ(json["chains"][1]["reason"], "hash mismatch");
  const auto one = audit::verify_chains(s.reader, std::string("car-1"));
  ASSERT_EQ(one.size(), 1u);
  EXPECT_TRUE(one[0].intact);
  EXPECT_THROW(audit::verify_chains(s.reader, std::string("")), std::invalid_argument);
}

TEST(AuditQueries, IntegritySharesPerZoneAndOverall) {
  AuditSample s;
  fill_sample(s);
  const auto report = audit::integrity(s.reader);
  EXPECT_EQ(report.records, 3u);
  ASSERT_EQ(report.groups.size(), 4u);  // ccz GBP, lez EUR, * EUR, * GBP
  const auto& ccz = report.groups[0];
  EXPECT_EQ(ccz.zone, "ccz");
  ASSERT_EQ(ccz.by_evidence.size(), 4u);
  EXPECT_EQ(ccz.by_evidence[0].name, "good");
  EXPECT_DOUBLE_EQ(ccz.by_evidence[0].distance_share, 100.0 / 160.0);
  EXPECT_DOUBLE_EQ(ccz.by_evidence[0].amount_share, 150.0 / 200.0);
  EXPECT_DOUBLE_EQ(ccz.by_evidence[1].distance_share, 60.0 / 160.0);
  EXPECT_EQ(ccz.by_evidence[2].records, 0u);
  EXPECT_EQ(ccz.by_status[1].name, "lower_bound");
  EXPECT_DOUBLE_EQ(ccz.by_status[1].amount_share, 0.25);
  for (const auto& g : report.groups) {  // the classes partition each group
    double d = 0, a = 0;
    for (const auto& sh : g.by_evidence) {
      d += sh.distance_share;
      a += sh.amount_share;
    }
    EXPECT_NEAR(a, 1.0, 1e-12) << g.zone;
    EXPECT_NEAR(d, g.distance_m > 0 ? 1.0 : 0.0, 1e-12) << g.zone;
  }
  const auto& lez = report.groups[1];
  EXPECT_EQ(lez.zone, "lez");
  EXPECT_DOUBLE_EQ(lez.by_evidence[3].amount_share, 1.0);  // entry
  EXPECT_EQ(report.groups[3].zone, "*");
  EXPECT_EQ(audit::to_json(report)["groups"][0]["by_evidence"]["good"]["records"], 1);
}

}  // namespace
}  // namespace urbantoll
