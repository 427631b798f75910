// SqliteFixStore: bounded commit delay, the (vehicle, time_ns) key, migration, refusal of bad files,
// and that failing commits (a full database) lose nothing.
#include "tolling/store/sqlite_fix_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace urbantoll::store {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

class TempDb {
 public:
  TempDb()
      : path_(std::filesystem::temp_directory_path() /
              ("fixstore_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".db")) {
    remove();
  }
  ~TempDb() { remove(); }
  std::string path() const { return path_.string(); }

 private:
  void remove() {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_.string() + suffix);
  }
  std::filesystem::path path_;
};

std::int64_t gps_ns(int week, double tow) { return std::llround((week * 604800 + tow) * 1e9); }

// A fix of epoch `tow` (GPS week 2100); seq and time are independent, as on a vehicle.
FixRecord row(const std::string& vehicle, std::uint64_t seq, double tow,
              const std::string& status = "valid") {
  FixRecord r;
  r.vehicle = vehicle;
  r.seq = seq;
  r.week = 2100;
  r.tow = tow;
  r.stamp = tow;
  r.time_ns = gps_ns(r.week, tow);
  r.x = 4.0e6;
  r.lat = 48.1;
  r.lon = 11.5;
  r.vel_e = 1.5;
  r.status = status;
  r.mode = "track";
  r.nsat = 9;
  r.nsat_in = 12;
  r.excluded = "G05 E11";
  r.epoch_sent_time_s = 1.0e9 + static_cast<double>(seq);
  return r;
}
FixRecord row(const std::string& vehicle, std::uint64_t seq) {
  return row(vehicle, seq, 1000.0 + static_cast<double>(seq));
}

// Runs SQL on a separate connection, as an operator would; rows as "a|b\n".
std::string query(const std::string& path, const std::string& sql, int flags = SQLITE_OPEN_READONLY) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, flags, nullptr), SQLITE_OK);
  std::string out;
  const char* tail = sql.c_str();
  while (*tail) {
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, tail, -1, &st, &tail), SQLITE_OK) << sqlite3_errmsg(db);
    if (!st) break;
    int rc;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) {
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        if (c) out += '|';
        const unsigned char* t = sqlite3_column_text(st, c);
        out += t ? reinterpret_cast<const char*>(t) : "NULL";
      }
      out += '\n';
    }
    EXPECT_EQ(rc, SQLITE_DONE) << sqlite3_errmsg(db);
    sqlite3_finalize(st);
  }
  sqlite3_close(db);
  return out;
}
std::string write_sql(const std::string& path, const std::string& sql) {
  return query(path, sql, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
}

template <class Pred>
bool eventually(Pred pred, std::chrono::milliseconds timeout = 5s) {
  const auto end = Clock::now() + timeout;
  while (!pred()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

std::string thrown_message(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "(nothing thrown)";
}

// Collects on_error messages (writer thread) for the test thread.
struct Errors {
  std::mutex m;
  std::vector<std::string> messages;
  void add(const std::string& s) {
    std::lock_guard lock(m);
    messages.push_back(s);
  }
  std::size_t count_containing(const std::string& needle) {
    std::lock_guard lock(m);
    std::size_t n = 0;
    for (const auto& s : messages) n += s.find(needle) != std::string::npos;
    return n;
  }
  std::string last() {
    std::lock_guard lock(m);
    return messages.empty() ? "" : messages.back();
  }
};

// A database small enough to fill: a handful of pages hold the schema and a few dozen rows.
SqliteFixStoreOptions small_disk(Errors& errors) {
  SqliteFixStoreOptions o;
  o.max_pages = 8;
  o.batch_rows = 50;
  o.retry_initial = 5ms;
  o.retry_max = 40ms;
  o.on_error = [&errors](const std::string& s) { errors.add(s); };
  return o;
}

TEST(SqliteFixStore, WritesRowsInWalModeWithSchemaVersion4) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    for (std::uint64_t s = 1; s <= 10; ++s) store.append(row("veh-1", s));
    EXPECT_TRUE(store.flush());
    EXPECT_EQ(store.stored(), 10u);
    EXPECT_EQ(query(db.path(), "SELECT count(*) FROM fixes"), "10\n");
  }
  EXPECT_EQ(query(db.path(), "PRAGMA journal_mode"), "wal\n");
  EXPECT_EQ(query(db.path(), "PRAGMA user_version"), "4\n");
  EXPECT_EQ(
      query(db.path(),
            "SELECT vehicle, time_ns, seq, week, stamp, vel_e, status, mode, nsat, nsat_in, excluded "
            "FROM fixes WHERE seq = 3"),
      "veh-1|" + std::to_string(gps_ns(2100, 1003.0)) + "|3|2100|1003.0|1.5|valid|track|9|12|G05 E11\n");
}

TEST(SqliteFixStore, CommitsWithoutFlushWithinTheCommitDelay) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.batch_rows = 1000;  // far more than appended: only the delay bound can commit them
  o.linger = 50ms;
  o.max_commit_delay = 200ms;
  std::atomic<int> committed{0};
  o.on_committed = [&](const FixRecord&, bool, double) { ++committed; };
  SqliteFixStore store(db.path(), o);
  for (std::uint64_t s = 1; s <= 20; ++s) {  // a low rate: 20 rows over ~100 ms
    store.append(row("v", s));
    std::this_thread::sleep_for(5ms);
  }
  const auto last_append = Clock::now();
  // Poll from a separate connection; 3 s is generous for a loaded 2-core machine and still a
  // tenth of what the old store took (it waited for batch_rows rows or 30 s).
  EXPECT_TRUE(eventually([&] { return query(db.path(), "SELECT count(*) FROM fixes") == "20\n"; }, 3s));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - last_append).count(), 3.0);
  EXPECT_EQ(committed.load(), 20);
  EXPECT_EQ(store.health().queued, 0u);
}

TEST(SqliteFixStore, LingerWaitsForMoreRowsBeforeAnIdleCommit) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.linger = 300ms;
  o.max_commit_delay = 1000ms;
  std::mutex m;
  std::vector<double> waits;
  o.on_committed = [&](const FixRecord&, bool, double wait_s) {
    std::lock_guard lock(m);
    waits.push_back(wait_s);
  };
  SqliteFixStore store(db.path(), o);
  store.append(row("v", 1));
  ASSERT_TRUE(eventually([&] { return store.stored() == 1; }, 3s));
  std::lock_guard lock(m);
  ASSERT_EQ(waits.size(), 1u);
  EXPECT_GE(waits[0], 0.29);  // a wait is never shorter than asked
}

TEST(SqliteFixStore, FlushEndsALinger) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.linger = 1000ms;
  SqliteFixStore store(db.path(), o);
  store.append(row("v", 1));
  const auto t0 = Clock::now();
  EXPECT_TRUE(store.flush(5s));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 0.9);
  EXPECT_EQ(store.stored(), 1u);
}

struct Committed {
  FixRecord stored;
  bool inserted;
  std::thread::id thread;
};

TEST(SqliteFixStore, DuplicateEpochKeepsTheFirstRowAndReportsIt) {
  TempDb db;
  SqliteFixStoreOptions o;
  std::mutex m;
  std::vector<Committed> seen;
  o.on_committed = [&](const FixRecord& r, bool inserted, double) {
    std::lock_guard lock(m);
    seen.push_back({r, inserted, std::this_thread::get_id()});
  };
  SqliteFixStore store(db.path(), o);
  FixRecord first = row("a", 1, 500.0, "valid");
  FixRecord again = row("a", 7, 500.0, "failed");  // same epoch, other seq (re-sent after a reboot)
  again.x = 1.0;
  FixRecord later = row("a", 9, 500.0, "excluded");
  store.append(first);
  store.append(again);               // probably the same transaction
  store.append(row("b", 1, 500.0));  // other vehicle, same epoch: a different row
  ASSERT_TRUE(store.flush());
  store.append(later);  // a later transaction
  ASSERT_TRUE(store.flush());
  EXPECT_EQ(store.stored(), 2u);
  EXPECT_EQ(store.duplicates(), 2u);
  EXPECT_EQ(store.failed(), 0u);
  EXPECT_EQ(query(db.path(), "SELECT vehicle, seq, status, x FROM fixes ORDER BY vehicle"),
            "a|1|valid|4000000.0\nb|1|valid|4000000.0\n");

  std::lock_guard lock(m);
  ASSERT_EQ(seen.size(), 4u);  // once per row, in append order
  EXPECT_TRUE(seen[0].inserted);
  EXPECT_EQ(seen[0].stored.seq, 1u);
  for (const std::size_t i : {std::size_t{1}, std::size_t{3}}) {
    SCOPED_TRACE(i);
    EXPECT_FALSE(seen[i].inserted);
    EXPECT_EQ(seen[i].stored.seq, 1u);  // the stored row's columns...
    EXPECT_EQ(seen[i].stored.status, "valid");
    EXPECT_EQ(seen[i].stored.x, 4.0e6);
    EXPECT_EQ(seen[i].stored.time_ns, first.time_ns);
    EXPECT_EQ(seen[i].stored.excluded, "G05 E11");
    EXPECT_EQ(seen[i].stored.nsat_in, 12);
  }
  EXPECT_EQ(seen[1].stored.epoch_sent_time_s, again.epoch_sent_time_s);  // ...with the appended sent time
  EXPECT_EQ(seen[3].stored.epoch_sent_time_s, later.epoch_sent_time_s);
  EXPECT_TRUE(seen[2].inserted);
  EXPECT_EQ(seen[2].stored.vehicle, "b");
  for (const auto& c : seen) EXPECT_NE(c.thread, std::this_thread::get_id());  // the writer thread
}

TEST(SqliteFixStore, SequenceRestartAtAnotherTimeIsANewRow) {
  TempDb db;
  SqliteFixStore store(db.path());
  store.append(row("a", 1, 100.0));
  store.append(row("a", 1, 200.0));  // the on-board unit rebooted: seq 1 again, a later epoch
  ASSERT_TRUE(store.flush());
  EXPECT_EQ(store.stored(), 2u);
  EXPECT_EQ(store.duplicates(), 0u);
  EXPECT_EQ(query(db.path(), "SELECT seq, tow FROM fixes ORDER BY time_ns"), "1|100.0\n1|200.0\n");
}

TEST(SqliteFixStore, ReopenKeepsRowsAndSummarisesThem) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    EXPECT_EQ(store.summary_at_open().rows, 0u);
    EXPECT_EQ(store.summary_at_open().newest_time_ns, 0);
    for (std::uint64_t s = 1; s <= 5; ++s) store.append(row("v", s));
    store.append(row("w", 1));
  }  // the destructor flushes
  SqliteFixStore store(db.path());
  EXPECT_EQ(store.summary_at_open().rows, 6u);
  EXPECT_EQ(store.summary_at_open().vehicles, 2u);
  EXPECT_EQ(store.summary_at_open().newest_time_ns, gps_ns(2100, 1005.0));
  for (std::uint64_t s = 4; s <= 8; ++s) store.append(row("v", s));
  ASSERT_TRUE(store.flush());
  EXPECT_EQ(store.stored(), 3u);
  EXPECT_EQ(store.duplicates(), 2u);
  EXPECT_EQ(query(db.path(), "SELECT count(*), min(seq), max(seq) FROM fixes WHERE vehicle = 'v'"),
            "8|1|8\n");
}

TEST(SqliteFixStore, MigratesAVersion1Database) {
  TempDb db;
  write_sql(db.path(),
            "CREATE TABLE fixes(vehicle TEXT NOT NULL, seq INTEGER NOT NULL, week INTEGER, tow REAL, x REAL, "
            "y REAL, z REAL, lat REAL, lon REAL, h REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, "
            "nsat INTEGER, excluded TEXT, PRIMARY KEY(vehicle, seq));"
            "INSERT INTO fixes VALUES('a', 1, 2100, 1001.5, 1, 2, 3, 48.1, 11.5, 500, 'valid', 'track', 5, "
            "7, 9, 'G05');"
            "INSERT INTO fixes VALUES('a', 2, 2100, 1002.5, 1, 2, 3, 48.1, 11.5, 500, 'valid', 'track', 5, "
            "7, 9, '');"
            "INSERT INTO fixes VALUES('b', 1, -1, 12.25, 1, 2, 3, 48.1, 11.5, 500, 'valid', 'spp', 5, 7, "
            "8, '');");
  ASSERT_EQ(query(db.path(), "PRAGMA user_version"), "0\n");
  {
    SqliteFixStore store(db.path());
    EXPECT_EQ(store.summary_at_open().rows, 3u);
    EXPECT_EQ(store.summary_at_open().vehicles, 2u);
    store.append(row("a", 5, 1001.5));  // the migrated epoch, re-sent with another seq
    store.append(row("a", 3, 1003.5));
    ASSERT_TRUE(store.flush());
    EXPECT_EQ(store.duplicates(), 1u);
    EXPECT_EQ(store.stored(), 1u);
  }
  EXPECT_EQ(query(db.path(), "PRAGMA user_version"), "4\n");
  EXPECT_EQ(query(db.path(), "SELECT count(*) FROM sqlite_master WHERE name = 'fixes_v1'"), "0\n");
  EXPECT_EQ(query(db.path(),
                  "SELECT vehicle, seq, time_ns, week, tow, stamp, vel_e, vel_n, vel_u, nsat, nsat_in, "
                  "excluded FROM fixes ORDER BY vehicle, time_ns"),
            "a|1|" + std::to_string(gps_ns(2100, 1001.5)) + "|2100|1001.5|1001.5|0.0|0.0|0.0|9|0|G05\n" +
                "a|2|" + std::to_string(gps_ns(2100, 1002.5)) + "|2100|1002.5|1002.5|0.0|0.0|0.0|9|0|\n" +
                "a|3|" + std::to_string(gps_ns(2100, 1003.5)) +
                "|2100|1003.5|1003.5|1.5|0.0|0.0|9|12|G05 E11\n" +
                "b|1|12250000000|-1|12.25|12.25|0.0|0.0|0.0|8|0|\n");
}

TEST(SqliteFixStore, StoresTheRoadMatch) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    FixRecord r = row("veh-1", 1);
    r.road = "matched";
    r.segment = "4256:3";
    r.along_m = 12.5;
    r.lateral_m = -1.25;
    r.road_margin = 3.5;
    store.append(r);
    store.append(row("veh-1", 2));  // no roads: NULL road, empty segment
    ASSERT_TRUE(store.flush());
  }
  EXPECT_EQ(query(db.path(),
                  "SELECT seq, coalesce(road, 'null'), segment, along_m, lateral_m, road_margin FROM fixes "
                  "ORDER BY seq"),
            "1|matched|4256:3|12.5|-1.25|3.5\n2|null||0.0|0.0|0.0\n");
}

TEST(SqliteFixStore, MigratesAVersion2Database) {
  TempDb db;
  write_sql(db.path(),
            "CREATE TABLE fixes(vehicle TEXT NOT NULL, time_ns INTEGER NOT NULL, seq INTEGER NOT NULL, "
            "week INTEGER, tow REAL, stamp REAL, x REAL, y REAL, z REAL, lat REAL, lon REAL, h REAL, "
            "vel_e REAL, vel_n REAL, vel_u REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, nsat INTEGER, "
            "nsat_in INTEGER, excluded TEXT, PRIMARY KEY(vehicle, time_ns));"
            "INSERT INTO fixes VALUES('a', 5, 1, 2100, 1001.5, 1001.5, 1, 2, 3, 48.1, 11.5, 500, 0, 0, 0, "
            "'valid', 'track', 5, 7, 9, 12, 'G05');"
            "PRAGMA user_version = 2;");
  {
    SqliteFixStore store(db.path());
    EXPECT_EQ(store.summary_at_open().rows, 1u);
    FixRecord r = row("a", 2);
    r.road = "matched";
    r.segment = "7:0";
    store.append(r);
    ASSERT_TRUE(store.flush());
  }
  EXPECT_EQ(query(db.path(), "PRAGMA user_version"), "4\n");
  EXPECT_EQ(query(db.path(),
                  "SELECT seq, coalesce(road, 'null'), coalesce(segment, 'null') FROM fixes ORDER BY seq"),
            "1|null|null\n2|matched|7:0\n");
}

TEST(SqliteFixStore, RefusesANewerSchemaVersion) {
  TempDb db;
  write_sql(db.path(), "CREATE TABLE fixes(x); PRAGMA user_version = 5;");
  const std::string msg = thrown_message([&] { SqliteFixStore store(db.path()); });
  EXPECT_NE(msg.find(db.path()), std::string::npos) << msg;
  EXPECT_NE(msg.find("version 5"), std::string::npos) << msg;
  EXPECT_EQ(query(db.path(), "PRAGMA user_version"), "5\n");  // untouched
}

TEST(SqliteFixStore, RefusesACorruptDatabase) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    for (std::uint64_t s = 1; s <= 5000; ++s) store.append(row("veh-" + std::to_string(s % 7), s));
  }
  const auto size = std::filesystem::file_size(db.path());
  ASSERT_GT(size, 40u * 4096u);  // the WAL was checkpointed into the file at close
  {
    std::fstream f(db.path(), std::ios::in | std::ios::out | std::ios::binary);
    std::mt19937 rng(42);
    std::string garbage(4096 * 4, '\0');
    for (char& c : garbage) c = static_cast<char>(rng());
    f.seekp(static_cast<std::streamoff>((size / 4096 / 2) * 4096));  // four pages in the middle
    f.write(garbage.data(), static_cast<std::streamsize>(garbage.size()));
  }
  const std::string msg = thrown_message([&] { SqliteFixStore store(db.path()); });
  EXPECT_NE(msg.find(db.path() + ": database is corrupt (quick_check: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("refusing to use it"), std::string::npos) << msg;
}

TEST(SqliteFixStore, RefusesAFileThatIsNotADatabase) {
  TempDb db;
  {
    std::ofstream f(db.path());
    for (int i = 0; i < 200; ++i) f << "vehicle,seq,week,tow\nveh-1," << i << ",2100,1000\n";
  }
  const std::string msg = thrown_message([&] { SqliteFixStore store(db.path()); });
  EXPECT_EQ(msg, db.path() + ": not an SQLite database");
}

// The server evicts a vehicle only once answered() reaches the ticket of its last row: by then the
// row's commit callback (which publishes the fix) has run. Regression: evicting earlier left 2-3
// of 10000 fix instances registered after their unregister.
TEST(SqliteFixStore, TicketIsAnsweredOnlyAfterItsCallbackRan) {
  TempDb db;
  Errors errors;
  SqliteFixStoreOptions o = small_disk(errors);
  std::atomic<std::uint64_t> callbacks{0};
  o.on_committed = [&](const FixRecord&, bool, double) { callbacks.fetch_add(1); };
  SqliteFixStore store(db.path(), o);
  std::uint64_t last = 0;
  for (std::uint64_t s = 1; s <= 500; ++s) {
    const std::uint64_t t = store.append(row("veh-1", s));
    EXPECT_EQ(t, last + 1);
    last = t;
  }
  ASSERT_TRUE(eventually([&] { return !store.health().healthy; }));  // the disk is full
  EXPECT_LT(store.answered(), last);                                 // not every row answered
  EXPECT_LE(store.answered(), callbacks.load());  // a callback runs before its row counts as answered
  store.set_max_pages(100000);
  ASSERT_TRUE(store.flush(10s));
  EXPECT_EQ(store.answered(), last);
  EXPECT_EQ(callbacks.load(), last);
}

TEST(SqliteFixStore, FullDatabaseKeepsEveryRowUntilThereIsRoom) {
  TempDb db;
  Errors errors;
  SqliteFixStoreOptions o = small_disk(errors);
  std::mutex m;
  std::map<std::int64_t, int> inserted_once;
  o.on_committed = [&](const FixRecord& r, bool inserted, double) {
    std::lock_guard lock(m);
    if (inserted) ++inserted_once[r.time_ns];
  };
  SqliteFixStore store(db.path(), o);
  constexpr std::uint64_t kRows = 500;
  for (std::uint64_t s = 1; s <= kRows; ++s) store.append(row("veh-" + std::to_string(s % 3), s));

  ASSERT_TRUE(eventually([&] { return !store.health().healthy; }));
  EXPECT_FALSE(store.flush(200ms));  // failing: the rows stay queued
  const StoreHealth h = store.health();
  EXPECT_FALSE(h.healthy);
  EXPECT_GT(h.commit_failures, 0u);
  EXPECT_GT(h.queued, 0u);
  EXPECT_GT(h.oldest_queued_s, 0.1);
  EXPECT_NE(h.last_error.find(db.path() + ": "), std::string::npos) << h.last_error;
  EXPECT_NE(h.last_error.find("(SQLITE_FULL"), std::string::npos) << h.last_error;
  EXPECT_GT(errors.count_containing("SQLITE_FULL"), 0u);
  EXPECT_EQ(store.stored() + h.queued, kRows);  // nothing dropped
  EXPECT_EQ(store.failed(), 0u);

  store.set_max_pages(100000);
  ASSERT_TRUE(store.flush(10s));
  EXPECT_EQ(store.stored(), kRows);
  EXPECT_EQ(store.duplicates(), 0u);
  EXPECT_EQ(store.failed(), 0u);
  EXPECT_TRUE(store.health().healthy);
  EXPECT_EQ(store.health().queued, 0u);
  EXPECT_EQ(errors.count_containing("recovered after"), 1u);
  EXPECT_EQ(query(db.path(), "SELECT count(*), count(DISTINCT time_ns) FROM fixes"), "500|500\n");
  std::lock_guard lock(m);
  EXPECT_EQ(inserted_once.size(), kRows);
  for (const auto& [t, n] : inserted_once) EXPECT_EQ(n, 1) << t;  // exactly once
}

TEST(SqliteFixStore, AppendBlocksWhileFailingAndTheQueueIsFull) {
  TempDb db;
  Errors errors;
  SqliteFixStoreOptions o = small_disk(errors);
  o.batch_rows = 10;
  o.max_queued_rows = 60;
  SqliteFixStore store(db.path(), o);
  std::atomic<std::uint64_t> appended{0};
  std::thread producer([&] {
    for (std::uint64_t s = 1; s <= 400; ++s) {
      store.append(row("v", s));
      ++appended;
    }
  });
  ASSERT_TRUE(eventually([&] { return !store.health().healthy; }));
  std::this_thread::sleep_for(300ms);
  EXPECT_LT(appended.load(), 400u);       // the producer is held back...
  EXPECT_LE(store.health().queued, 60u);  // ...at the queue limit
  store.set_max_pages(100000);
  producer.join();
  ASSERT_TRUE(store.flush(10s));
  EXPECT_EQ(store.stored(), 400u);
  EXPECT_EQ(query(db.path(), "SELECT count(*) FROM fixes"), "400\n");
}

TEST(SqliteFixStore, DestructorGivesUpAfterTheDelayAndCountsTheRows) {
  TempDb db;
  Errors errors;
  SqliteFixStoreOptions o = small_disk(errors);
  o.give_up_after = 300ms;
  constexpr std::uint64_t kRows = 300;
  double destroy_s = 0.0;
  {
    auto store = std::make_unique<SqliteFixStore>(db.path(), o);
    for (std::uint64_t s = 1; s <= kRows; ++s) store->append(row("v", s));
    ASSERT_TRUE(eventually([&] { return !store->health().healthy; }));
    const auto t0 = Clock::now();
    store.reset();
    destroy_s = std::chrono::duration<double>(Clock::now() - t0).count();
  }
  EXPECT_GE(destroy_s, 0.29);  // it tried for give_up_after...
  EXPECT_LT(destroy_s, 3.0);   // ...and did not hang
  const std::string last = errors.last();
  const auto at = last.find("gave up ");
  ASSERT_NE(at, std::string::npos) << last;
  const std::uint64_t given_up = std::stoull(last.substr(at + 8));
  EXPECT_GT(given_up, 0u);
  const std::uint64_t in_db = std::stoull(query(db.path(), "SELECT count(*) FROM fixes"));
  EXPECT_EQ(in_db + given_up, kRows);  // every row is either stored or counted as given up
}

TEST(SqliteFixStore, HealthyRunReportsNoFailures) {
  TempDb db;
  SqliteFixStore store(db.path());
  for (std::uint64_t s = 1; s <= 100; ++s) store.append(row("v", s));
  ASSERT_TRUE(store.flush());
  EXPECT_EQ(store.failed(), 0u);
  EXPECT_TRUE(store.health().healthy);
  EXPECT_EQ(store.health().commit_failures, 0u);
  EXPECT_EQ(store.health().last_error, "");
}

TEST(SqliteFixStore, ConcurrentAppendersWithBackPressure) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.batch_rows = 64;
  o.max_queued_rows = 256;
  SqliteFixStore store(db.path(), o);
  std::atomic<bool> done{false};
  std::size_t max_queued = 0;
  std::thread monitor([&] {
    while (!done) {
      max_queued = std::max(max_queued, store.health().queued);
      std::this_thread::sleep_for(1ms);
    }
  });
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&store, t] {
      for (std::uint64_t s = 1; s <= 2000; ++s) {
        store.append(row("veh-" + std::to_string(t), s));
        if (s % 500 == 0) {
          EXPECT_TRUE(store.flush());
        }
      }
    });
  for (auto& t : threads) t.join();
  done = true;
  monitor.join();
  ASSERT_TRUE(store.flush());
  EXPECT_EQ(store.stored(), 8000u);
  EXPECT_EQ(store.health().queued, 0u);
  EXPECT_LE(max_queued, 256u);
  EXPECT_EQ(query(db.path(), "SELECT count(*) FROM fixes"), "8000\n");
}

TEST(SqliteFixStore, ValidatesOptions) {
  TempDb db;
  const auto message = [&](auto edit) {
    SqliteFixStoreOptions o;
    edit(o);
    try {
      SqliteFixStore store(db.path(), o);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  EXPECT_NE(message([](auto& o) { o.batch_rows = 0; }).find("batch_rows"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.max_commit_delay = 0ms; }).find("max_commit_delay"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.max_commit_delay = 1001ms; }).find("max_commit_delay"),
            std::string::npos);
  EXPECT_NE(message([](auto& o) { o.linger = 1500ms; }).find("linger"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.linger = -1ms; }).find("linger"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.max_queued_rows = 10; }).find("max_queued_rows"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.retry_initial = 0ms; }).find("retry_initial"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.retry_max = 10ms; }).find("retry_max"), std::string::npos);
  EXPECT_NE(message([](auto& o) { o.give_up_after = -5ms; }).find("give_up_after"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(db.path()));  // rejected before the file is created
  EXPECT_EQ(message([](auto& o) { o.linger = 1000ms; }), "(accepted)");
}

TEST(SqliteFixStore, UnwritablePathThrows) {
  EXPECT_THROW(SqliteFixStore("/nonexistent-dir/x/fixes.db"), std::runtime_error);
}

}  // namespace
}  // namespace urbantoll::store
