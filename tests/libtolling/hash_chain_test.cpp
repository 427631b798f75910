// The hash chain's canonical text and SHA-256 (a published test vector), the verdict on broken
// chains, evidence/status names, URL redaction.
#include "tolling/store/hash_chain.hpp"

#include <gtest/gtest.h>

#include "tolling/store/store_url.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;

ChargeRecord record(std::uint64_t index) {
  ChargeRecord r;
  r.vehicle = "veh-1";
  r.zone = "ulez";
  r.trip = "2026-03-02T08:15:00Z";
  r.start_ns = 1456000000000000000 + static_cast<std::int64_t>(index);
  r.end_ns = r.start_ns + 60000000000;
  r.distance_m = 1234.5678;
  r.amount_minor = 250;
  r.currency = "GBP";
  r.evidence = charging::Evidence::Degraded;
  r.status = charging::ChargeStatus::LowerBound;
  r.band = "weekday-day";
  r.vehicle_class = "car";
  r.detail_json = "{\"fixes\": 3}";
  r.chain_index = index;
  return r;
}

std::vector<ChargeRecord> chain(int n) {
  std::vector<ChargeRecord> out;
  std::string prev = genesis_hash();
  for (int i = 1; i <= n; ++i) {
    ChargeRecord r = record(static_cast<std::uint64_t>(i));
    r.prev_hash = prev;
    r.hash = chain_hash(prev, r);
    prev = r.hash;
    out.push_back(r);
  }
  return out;
}

TEST(HashChain, Sha256MatchesThePublishedVector) {
  // FIPS 180-2, appendix B.1.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(genesis_hash(), std::string(64, '0'));
}

TEST(HashChain, CanonicalTextIsTheDocumentedFormat) {
  ChargeRecord r = record(7);
  r.detail_json = "{\"a\":\n\"b\\c\"}";
  EXPECT_EQ(
      canonical_text(r),
      "veh-1\nulez\n2026-03-02T08:15:00Z\n1456000000000000007\n1456000060000000007\n1234.568\n250\nGBP\n"
      "degraded\nlower_bound\nweekday-day\ncar\n{\"a\":\\n\"b\\\\c\"}\n7");
  EXPECT_EQ(chain_hash(genesis_hash(), r), sha256_hex(genesis_hash() + "\n" + canonical_text(r)));
}

TEST(HashChain, DistanceBelowAMillimetreDoesNotChangeTheHash) {
  ChargeRecord a = record(1), b = record(1);
  b.distance_m += 1e-5;  // the stored REAL may differ in its last bits from the computed one
  EXPECT_EQ(chain_hash(genesis_hash(), a), chain_hash(genesis_hash(), b));
  b.distance_m += 0.01;
  EXPECT_NE(chain_hash(genesis_hash(), a), chain_hash(genesis_hash(), b));
}

TEST(HashChain, VerdictNamesTheFirstBadRecord) {
  EXPECT_TRUE(verify_chain_records("veh-1", chain(5)).intact);
  EXPECT_TRUE(verify_chain_records("veh-1", {}).intact);

  auto tampered = chain(5);
  tampered[2].amount_minor = 1;
  ChainVerdict v = verify_chain_records("veh-1", tampered);
  EXPECT_FALSE(v.intact);
  EXPECT_EQ(v.first_bad_index, 3u);
  EXPECT_EQ(v.reason, "hash mismatch");
  EXPECT_EQ(v.records, 5u);

  auto gap = chain(5);
  gap.erase(gap.begin() + 1);
  v = verify_chain_records("veh-1", gap);
  EXPECT_EQ(v.first_bad_index, 3u);
  EXPECT_EQ(v.reason, "index gap");

  auto relinked = chain(5);  // a record re-hashed after tampering no longer links to its successor
  relinked[1].amount_minor = 1;
  relinked[1].hash = chain_hash(relinked[1].prev_hash, relinked[1]);
  v = verify_chain_records("veh-1", relinked);
  EXPECT_EQ(v.first_bad_index, 3u);
  EXPECT_EQ(v.reason, "prev_hash does not link");
}

TEST(ChargeRecordNames, RoundTrip) {
  for (auto e : {charging::Evidence::Good, charging::Evidence::Degraded, charging::Evidence::Bridged,
                 charging::Evidence::Entry}) {
    charging::Evidence back{};
    ASSERT_TRUE(charging::parse_evidence(charging::to_string(e), back));
    EXPECT_EQ(back, e);
  }
  for (auto s : {charging::ChargeStatus::Charged, charging::ChargeStatus::LowerBound,
                 charging::ChargeStatus::Held, charging::ChargeStatus::Capped}) {
    charging::ChargeStatus back{};
    ASSERT_TRUE(charging::parse_charge_status(charging::to_string(s), back));
    EXPECT_EQ(back, s);
  }
  charging::Evidence e{};
  EXPECT_FALSE(charging::parse_evidence("excellent", e));
  charging::ChargeStatus s{};
  EXPECT_FALSE(charging::parse_charge_status("", s));
}

TEST(StoreUrl, EngineOfAndRedaction) {
  EXPECT_EQ(engine_of("postgresql://u@h/db"), Engine::Postgres);
  EXPECT_EQ(engine_of("postgres://u@h/db"), Engine::Postgres);
  EXPECT_EQ(engine_of("/var/lib/urbantoll/fixes.db"), Engine::Sqlite);
  EXPECT_EQ(redact_db_url("postgresql://alice:s3cr%40t:x@db.example:5432/toll?sslmode=require"),
            "postgresql://alice:***@db.example:5432/toll?sslmode=require");
  EXPECT_EQ(redact_db_url("postgresql://alice@h/db?password=hunter2&sslmode=require"),
            "postgresql://alice@h/db?password=***&sslmode=require");
  EXPECT_EQ(redact_db_url("host=h password='a b' dbname=x"), "host=h password=*** dbname=x");
  EXPECT_EQ(redact_db_url("postgresql://alice@h:5432/db"), "postgresql://alice@h:5432/db");
  EXPECT_EQ(redact_db_url("/tmp/fixes.db"), "/tmp/fixes.db");
}

}  // namespace
}  // namespace urbantoll::store
