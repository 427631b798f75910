// The charge store and the audit reader on both engines (SQLite file, PostgreSQL server started
// by the test): chaining, idempotence, continuity across reopen, tampering and deletion found,
// the audit queries; SQLite's migration from version 3; PostgreSQL's fix store and reconnection.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "gnss/time/gnss_time.hpp"
#include "pg_test_server.hpp"
#include "test_support.hpp"
#include "tolling/store/hash_chain.hpp"
#include "tolling/store/pg_charge_store.hpp"
#include "tolling/store/pg_fix_store.hpp"
#include "tolling/store/sqlite_charge_store.hpp"
#include "tolling/store/sqlite_fix_store.hpp"
#include "tolling/store/store_url.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;
using namespace std::chrono_literals;

// GPS ns of a UTC instant, closed form: days since the GPS epoch plus GPS-UTC (18 s since 2017).
std::int64_t gps_ns_of_utc(int y, int m, int d, int hh, int mm, int ss) {
  const std::int64_t days = gnss::days_from_civil(y, m, d) - gnss::days_from_civil(1980, 1, 6);
  return ((days * 86400 + hh * 3600 + mm * 60 + ss) + 18) * 1000000000LL;
}

ChargeRecord charge(const std::string& vehicle, int k, const std::string& zone = "ulez") {
  ChargeRecord r;
  r.vehicle = vehicle;
  r.zone = zone;
  r.trip = "2026-03-02T08:00:00Z";
  r.start_ns = gps_ns_of_utc(2026, 3, 2, 8, 0, 0) + k * 60000000000LL;
  r.end_ns = r.start_ns + 30000000000LL;
  r.distance_m = 100.25 * k;
  r.amount_minor = 10 * k;
  r.currency = "GBP";
  r.evidence = k % 3 ? charging::Evidence::Good : charging::Evidence::Degraded;
  r.band = "weekday-day";
  r.vehicle_class = "car";
  r.detail_json = "{\"fixes\": " + std::to_string(k) + "}";
  return r;
}

FixRecord fix(const std::string& vehicle, std::int64_t time_ns) {
  FixRecord r;
  r.vehicle = vehicle;
  r.time_ns = time_ns;
  r.seq = static_cast<std::uint64_t>(time_ns / 1000000000LL);
  r.week = 2408;
  r.tow = 1.5;
  r.lat = 51.5;
  r.lon = -0.12;
  r.status = "valid";
  r.mode = "track";
  r.excluded = "G05";
  return r;
}

// A database of either engine: a temp file, or a fresh database on the shared test server.
class Db {
 public:
  explicit Db(Engine engine) : engine_(engine) {
    db_ = engine == Engine::Sqlite ? file_.str() : test::shared_pg_server().create_database();
  }
  ~Db() {
    for (const char* suffix : {"-wal", "-shm"}) std::filesystem::remove(file_.str() + suffix);
  }
  const std::string& name() const { return db_; }
  /// Runs SQL as an operator (or an attacker) would, outside the store.
  void sql(const std::string& statement) const {
    if (engine_ == Engine::Postgres) {
      test::shared_pg_server().psql(db_, statement);
      return;
    }
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(db_.c_str(), &db), SQLITE_OK);
    char* err = nullptr;
    const int rc = sqlite3_exec(db, statement.c_str(), nullptr, nullptr, &err);
    EXPECT_EQ(rc, SQLITE_OK) << (err ? err : "");
    sqlite3_free(err);
    sqlite3_close(db);
  }

 private:
  Engine engine_;
  test::TempFile file_;
  std::string db_;
};

std::unique_ptr<ChargeStore> open_charges(Engine engine, const std::string& db, ChargeStoreOptions o = {}) {
  if (engine == Engine::Postgres) return std::make_unique<PgChargeStore>(db, std::move(o));
  return std::make_unique<SqliteChargeStore>(db, std::move(o));
}

class ChargeStoreTest : public ::testing::TestWithParam<Engine> {
 protected:
  Db db_{GetParam()};
  void write(const std::vector<ChargeRecord>& records, std::uint64_t expect_stored) {
    auto store = open_charges(GetParam(), db_.name());
    for (const auto& r : records) store->append(r);
    ASSERT_TRUE(store->flush(10s));
    EXPECT_EQ(store->stored(), expect_stored);
    EXPECT_EQ(store->duplicates(), records.size() - expect_stored);
    EXPECT_TRUE(store->health().healthy);
  }
};

TEST_P(ChargeStoreTest, ChainsEachVehicleAndVerifies) {
  std::vector<ChargeRecord> records;
  for (int k = 1; k <= 8; ++k)
    for (const char* v : {"veh-b", "veh-a", "veh-c"}) records.push_back(charge(v, k));
  write(records, records.size());
  auto reader = open_reader(db_.name());
  EXPECT_EQ(reader->vehicles(), (std::vector<std::string>{"veh-a", "veh-b", "veh-c"}));
  for (const std::string v : {"veh-a", "veh-b", "veh-c"}) {
    const ChainVerdict verdict = reader->verify_chain(v);
    EXPECT_TRUE(verdict.intact) << v << ": " << verdict.reason << " at " << verdict.first_bad_index;
    EXPECT_EQ(verdict.records, 8u);
    ChargeQuery q;
    q.vehicle = v;
    const auto stored = reader->charges(q);
    ASSERT_EQ(stored.size(), 8u);
    std::string prev = genesis_hash();
    for (std::size_t i = 0; i < stored.size(); ++i) {  // append order = start order here
      const ChargeRecord expected = charge(v, static_cast<int>(i) + 1);
      EXPECT_EQ(stored[i].chain_index, i + 1);
      EXPECT_EQ(stored[i].prev_hash, prev);
      EXPECT_EQ(stored[i].hash, sha256_hex(prev + "\n" + canonical_text(stored[i])));
      EXPECT_EQ(stored[i].distance_m, expected.distance_m);
      EXPECT_EQ(stored[i].detail_json, expected.detail_json);
      EXPECT_EQ(stored[i].evidence, expected.evidence);
      prev = stored[i].hash;
    }
  }
  EXPECT_TRUE(open_reader(db_.name())->verify_chain("nobody").intact);
}

TEST_P(ChargeStoreTest, ReRunIsIdempotentAndNotChainedAgain) {
  std::vector<ChargeRecord> records;
  for (int k = 1; k <= 6; ++k) records.push_back(charge("veh-1", k));
  write(records, 6);
  records.push_back(charge("veh-1", 7));
  records.push_back(charge("veh-1", 7));  // within one batch too
  write(records, 1);
  auto reader = open_reader(db_.name());
  const ChainVerdict v = reader->verify_chain("veh-1");
  EXPECT_TRUE(v.intact) << v.reason;
  EXPECT_EQ(v.records, 7u);
}

TEST_P(ChargeStoreTest, DuplicateCallbackGivesTheStoredRecord) {
  std::mutex m;
  std::vector<std::pair<ChargeRecord, bool>> seen;
  ChargeStoreOptions o;
  o.on_committed = [&](const ChargeRecord& r, bool inserted, double) {
    std::lock_guard lock(m);
    seen.emplace_back(r, inserted);
  };
  auto store = open_charges(GetParam(), db_.name(), o);
  store->append(charge("veh-1", 1));
  ASSERT_TRUE(store->flush(10s));
  ChargeRecord again = charge("veh-1", 1);
  again.amount_minor = 999;  // same key, other amount: the first record stays
  store->append(again);
  store->append(charge("veh-1", 2));
  ASSERT_TRUE(store->flush(10s));
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_TRUE(seen[0].second);
  EXPECT_FALSE(seen[1].second);
  EXPECT_EQ(seen[1].first.amount_minor, 10);
  EXPECT_EQ(seen[1].first.chain_index, 1u);
  EXPECT_EQ(seen[1].first.hash, seen[0].first.hash);
  EXPECT_TRUE(seen[2].second);
  EXPECT_EQ(seen[2].first.chain_index, 2u);
  EXPECT_EQ(seen[2].first.prev_hash, seen[0].first.hash);
}

TEST_P(ChargeStoreTest, ChainContinuesAcrossReopen) {
  write({charge("veh-1", 1), charge("veh-1", 2), charge("veh-2", 1)}, 3);
  write({charge("veh-1", 3), charge("veh-2", 2)}, 2);
  auto reader = open_reader(db_.name());
  ChargeQuery q;
  q.vehicle = "veh-1";
  const auto stored = reader->charges(q);
  ASSERT_EQ(stored.size(), 3u);
  EXPECT_EQ(stored[2].chain_index, 3u);
  EXPECT_EQ(stored[2].prev_hash, stored[1].hash);
  EXPECT_TRUE(reader->verify_chain("veh-1").intact);
  EXPECT_TRUE(reader->verify_chain("veh-2").intact);
}

TEST_P(ChargeStoreTest, TamperedDistanceIsNamed) {
  std::vector<ChargeRecord> records;
  for (int k = 1; k <= 6; ++k) records.push_back(charge("veh-1", k));
  write(records, 6);
  db_.sql("UPDATE charges SET distance_m = distance_m - 50 WHERE vehicle = 'veh-1' AND chain_index = 4");
  const ChainVerdict v = open_reader(db_.name())->verify_chain("veh-1");
  EXPECT_FALSE(v.intact);
  EXPECT_EQ(v.first_bad_index, 4u);
  EXPECT_EQ(v.reason, "hash mismatch");
}

TEST_P(ChargeStoreTest, UnknownEvidenceNameIsAMismatch) {
  write({charge("veh-1", 1), charge("veh-1", 2)}, 2);  // record 1 is "good", the parse default
  db_.sql("UPDATE charges SET evidence = 'excellent' WHERE vehicle = 'veh-1' AND chain_index = 1");
  const ChainVerdict v = open_reader(db_.name())->verify_chain("veh-1");
  EXPECT_FALSE(v.intact);
  EXPECT_EQ(v.first_bad_index, 1u);
}

TEST_P(ChargeStoreTest, DeletedMiddleRecordIsAnIndexGap) {
  std::vector<ChargeRecord> records;
  for (int k = 1; k <= 6; ++k) records.push_back(charge("veh-1", k));
  write(records, 6);
  db_.sql("DELETE FROM charges WHERE vehicle = 'veh-1' AND chain_index = 3");
  const ChainVerdict v = open_reader(db_.name())->verify_chain("veh-1");
  EXPECT_FALSE(v.intact);
  EXPECT_EQ(v.first_bad_index, 4u);
  EXPECT_EQ(v.reason, "index gap");
  EXPECT_EQ(v.records, 5u);
}

TEST_P(ChargeStoreTest, QueriesByZoneDayAndTrip) {
  ChargeRecord late = charge("veh-1", 1, "ccz");
  late.start_ns = gps_ns_of_utc(2026, 3, 2, 23, 59, 50);  // GPST already reads 3 March 00:00:08
  ChargeRecord next = charge("veh-1", 2, "ccz");
  next.start_ns = gps_ns_of_utc(2026, 3, 3, 0, 0, 1);
  next.trip = "2026-03-03T00:00:01Z";
  write({charge("veh-1", 1), charge("veh-2", 1), late, next}, 4);
  auto reader = open_reader(db_.name());
  ChargeQuery by_zone;
  by_zone.zone = "ccz";
  EXPECT_EQ(reader->charges(by_zone).size(), 2u);
  ChargeQuery by_day;
  by_day.day = "2026-03-02";
  const auto day = reader->charges(by_day);
  ASSERT_EQ(day.size(), 3u);
  EXPECT_EQ(day[0].vehicle, "veh-1");
  EXPECT_EQ(day[1].start_ns, late.start_ns);  // ordered by vehicle, start
  EXPECT_EQ(day[2].vehicle, "veh-2");
  by_day.day = "2026-03-03";
  ASSERT_EQ(reader->charges(by_day).size(), 1u);
  EXPECT_EQ(reader->charges(by_day)[0].trip, next.trip);
  ChargeQuery by_trip;
  by_trip.trip = next.trip;
  by_trip.vehicle = "veh-1";
  EXPECT_EQ(reader->charges(by_trip).size(), 1u);
  ChargeQuery limited;
  limited.limit = 2;
  EXPECT_EQ(reader->charges(limited).size(), 2u);
  ChargeQuery bad;
  bad.day = "2026-02-30";
  EXPECT_THROW(reader->charges(bad), std::invalid_argument);
}

TEST_P(ChargeStoreTest, FixesBehindACharge) {
  {
    StoreWriters w = open_writers(db_.name());
    for (int s = 0; s < 20; ++s) w.fixes->append(fix(s % 2 ? "veh-1" : "veh-2", 1000000000LL * (100 + s)));
    w.charges->append(charge("veh-1", 1));
    ASSERT_TRUE(w.fixes->flush(10s));
    ASSERT_TRUE(w.charges->flush(10s));
  }
  auto reader = open_reader(db_.name());
  const auto fixes = reader->fixes("veh-1", 1000000000LL * 105, 1000000000LL * 111);
  ASSERT_EQ(fixes.size(), 4u);  // 105, 107, 109, 111: both ends included
  EXPECT_EQ(fixes.front().time_ns, 1000000000LL * 105);
  EXPECT_EQ(fixes.back().time_ns, 1000000000LL * 111);
  EXPECT_EQ(fixes[1].excluded, "G05");
  EXPECT_EQ(fixes[1].lat, 51.5);
}

std::string engine_name(const ::testing::TestParamInfo<Engine>& p) {
  return p.param == Engine::Sqlite ? "Sqlite" : "Postgres";
}
INSTANTIATE_TEST_SUITE_P(Engines, ChargeStoreTest, ::testing::Values(Engine::Sqlite, Engine::Postgres),
                         engine_name);

TEST(SqliteChargeStore, MigratesAVersion3FileKeepingItsFixes) {
  test::TempFile file;
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.str().c_str(), &db), SQLITE_OK);
  ASSERT_EQ(sqlite3_exec(
                db,
                "CREATE TABLE fixes(vehicle TEXT NOT NULL, time_ns INTEGER NOT NULL, seq INTEGER NOT NULL, "
                "week INTEGER, tow REAL, stamp REAL, x REAL, y REAL, z REAL, lat REAL, lon REAL, h REAL, "
                "vel_e REAL, vel_n REAL, vel_u REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, nsat "
                "INTEGER, nsat_in INTEGER, excluded TEXT, road TEXT, segment TEXT, along_m REAL, lateral_m "
                "REAL, road_margin REAL, PRIMARY KEY(vehicle, time_ns));"
                "INSERT INTO fixes(vehicle, time_ns, seq, excluded) VALUES('a', 5, 1, 'G07');"
                "PRAGMA user_version = 3;",
                nullptr, nullptr, nullptr),
            SQLITE_OK);
  sqlite3_close(db);
  EXPECT_THROW(open_reader(file.str()), std::runtime_error);  // the audit does not migrate
  {
    SqliteChargeStore store(file.str());
    store.append(charge("a", 1));
    ASSERT_TRUE(store.flush(10s));
  }
  auto reader = open_reader(file.str());
  ASSERT_EQ(reader->fixes("a", 0, 10).size(), 1u);
  EXPECT_EQ(reader->fixes("a", 0, 10)[0].excluded, "G07");
  EXPECT_TRUE(reader->verify_chain("a").intact);
  SqliteFixStore fixes(file.str());  // the fix store opens version 4 as it is
  EXPECT_EQ(fixes.summary_at_open().rows, 1u);
  for (const char* suffix : {"-wal", "-shm"}) std::filesystem::remove(file.str() + suffix);
}

TEST(PgFixStore, StoresOnceAndGivesTheStoredRowOfADuplicate) {
  const std::string url = test::shared_pg_server().create_database();
  std::mutex m;
  std::vector<std::pair<FixRecord, bool>> seen;
  PgFixStoreOptions o;
  o.on_committed = [&](const FixRecord& r, bool inserted, double) {
    std::lock_guard lock(m);
    seen.emplace_back(r, inserted);
  };
  {
    PgFixStore store(url, o);
    FixRecord first = fix("v", 1000);
    first.road = "matched";
    first.segment = "42:1";
    first.along_m = 3.25;
    store.append(first);
    FixRecord again = fix("v", 1000);  // same epoch in the same batch: the first wins
    again.seq = 77;
    store.append(again);
    store.append(fix("v", 2000));
    ASSERT_TRUE(store.flush(10s));
    EXPECT_EQ(store.stored(), 2u);
    EXPECT_EQ(store.duplicates(), 1u);
  }
  PgFixStore reopened(url, o);
  EXPECT_EQ(reopened.summary_at_open().rows, 2u);
  FixRecord late = fix("v", 2000);
  late.seq = 99;
  late.epoch_sent_time_s = 12.5;
  reopened.append(late);
  ASSERT_TRUE(reopened.flush(10s));
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_TRUE(seen[0].second);
  EXPECT_FALSE(seen[1].second);
  EXPECT_EQ(seen[1].first.seq, seen[0].first.seq);
  EXPECT_EQ(seen[1].first.segment, "42:1");
  EXPECT_FALSE(seen[3].second);
  EXPECT_EQ(seen[3].first.seq, fix("v", 2000).seq);
  EXPECT_EQ(seen[3].first.epoch_sent_time_s, 12.5);
  auto reader = open_reader(url);
  const auto rows = reader->fixes("v", 0, 5000);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].road, "matched");
  EXPECT_EQ(rows[0].along_m, 3.25);
  EXPECT_EQ(rows[1].road, "");
}

TEST(PgFixStore, CopyKeepsTabsNewlinesAndBackslashesInText) {
  const std::string url = test::shared_pg_server().create_database();
  FixRecord odd = fix("veh\t1", 5);
  odd.excluded = "a\tb\\c\nd\\N";
  odd.status = "\\N";  // the text, not NULL
  {
    PgFixStore store(url);
    store.append(odd);
    ASSERT_TRUE(store.flush(10s));
  }
  const auto rows = open_reader(url)->fixes(odd.vehicle, 0, 10);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].excluded, odd.excluded);
  EXPECT_EQ(rows[0].status, odd.status);
  EXPECT_EQ(rows[0].road, "");  // NULL
}

TEST(PgFixStore, ValuesMethodStoresOnceToo) {
  const std::string url = test::shared_pg_server().create_database();
  std::mutex m;
  std::vector<std::pair<FixRecord, bool>> seen;
  PgFixStoreOptions o;
  o.on_committed = [&](const FixRecord& r, bool inserted, double) {
    std::lock_guard lock(m);
    seen.emplace_back(r, inserted);
  };
  PgFixStore store(url, o, PgWriteMethod::Values);
  store.append(fix("v", 1000));
  FixRecord again = fix("v", 1000);
  again.seq = 77;
  store.append(again);
  ASSERT_TRUE(store.flush(10s));
  store.append(again);
  store.append(fix("v", 3000));
  ASSERT_TRUE(store.flush(10s));
  EXPECT_EQ(store.stored(), 2u);
  EXPECT_EQ(store.duplicates(), 2u);
  ASSERT_EQ(seen.size(), 4u);
  EXPECT_FALSE(seen[1].second);
  EXPECT_FALSE(seen[2].second);
  EXPECT_EQ(seen[2].first.seq, fix("v", 1000).seq);
  EXPECT_TRUE(seen[3].second);
}

TEST(PgFixStore, ReconnectsAfterTheConnectionIsLost) {
  const std::string url = test::shared_pg_server().create_database();
  PgFixStoreOptions o;
  o.retry_initial = 10ms;
  o.retry_max = 100ms;
  PgFixStore store(url, o);
  for (int i = 0; i < 100; ++i) store.append(fix("v", i));
  ASSERT_TRUE(store.flush(10s));
  test::shared_pg_server().psql(
      url,
      "SELECT pg_terminate_backend(pid) FROM pg_stat_activity WHERE application_name = 'urbantoll-fixes'");
  for (int i = 100; i < 200; ++i) store.append(fix("v", i));
  ASSERT_TRUE(store.flush(10s));
  EXPECT_EQ(store.stored(), 200u);
  EXPECT_GE(store.health().commit_failures, 1u);
  EXPECT_TRUE(store.health().healthy);
  EXPECT_EQ(test::shared_pg_server().psql(url, "SELECT count(*) FROM fixes"), "200\n");
}

TEST(PgFixStore, RefusesANewerSchemaAndNeverNamesThePassword) {
  const std::string url = test::shared_pg_server().create_database();
  { PgFixStore store(url); }
  EXPECT_EQ(test::shared_pg_server().psql(url, "SELECT version FROM schema_version"), "4\n");
  test::shared_pg_server().psql(url, "UPDATE schema_version SET version = 5");
  try {
    PgFixStore store(url);
    ADD_FAILURE() << "opened a version 5 database";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("version 5"), std::string::npos) << e.what();
  }
  const std::string secret_url = "postgresql://postgres:topsecret@127.0.0.1:1/none?connect_timeout=2";
  try {
    PgFixStore store(secret_url);
    ADD_FAILURE() << "connected to port 1";
  } catch (const std::runtime_error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.find("topsecret"), std::string::npos) << msg;
    EXPECT_NE(msg.find("postgresql://postgres:***@127.0.0.1:1/none"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace urbantoll::store
