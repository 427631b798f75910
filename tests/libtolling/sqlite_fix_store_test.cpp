#include "tolling/store/sqlite_fix_store.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace urbantoll::store {
namespace {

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

FixRecord row(const std::string& vehicle, std::uint64_t seq, const std::string& status = "valid") {
  FixRecord r;
  r.vehicle = vehicle;
  r.seq = seq;
  r.week = 2100;
  r.tow = 1000.0 + static_cast<double>(seq);
  r.x = 4.0e6;
  r.lat = 48.1;
  r.lon = 11.5;
  r.status = status;
  r.mode = "track";
  r.nsat = 9;
  r.excluded = "G05 E11";
  return r;
}

// Reads with a separate connection, as an operator would.
std::string query(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::string out;
  while (sqlite3_step(st) == SQLITE_ROW) {
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      if (c) out += '|';
      const unsigned char* t = sqlite3_column_text(st, c);
      out += t ? reinterpret_cast<const char*>(t) : "NULL";
    }
    out += '\n';
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

TEST(SqliteFixStore, WritesRowsInWalMode) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    for (std::uint64_t s = 1; s <= 10; ++s) store.append(row("veh-1", s));
    store.flush();
    EXPECT_EQ(store.stored(), 10u);
    EXPECT_EQ(query(db.path(), "SELECT count(*) FROM fixes"), "10\n");
  }
  EXPECT_EQ(query(db.path(), "PRAGMA journal_mode"), "wal\n");
  EXPECT_EQ(
      query(db.path(), "SELECT vehicle, seq, week, status, mode, nsat, excluded FROM fixes WHERE seq = 3"),
      "veh-1|3|2100|valid|track|9|G05 E11\n");
}

TEST(SqliteFixStore, BatchesByRowCount) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.batch_rows = 100;
  o.batch_interval = std::chrono::milliseconds(60000);  // only the row count can trigger a commit
  SqliteFixStore store(db.path(), o);
  for (std::uint64_t s = 1; s <= 250; ++s) store.append(row("v", s));
  for (int i = 0; i < 200 && store.stored() < 200; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(store.stored(), 200u);  // two full batches, the rest waits
  store.flush();
  EXPECT_EQ(store.stored(), 250u);
}

TEST(SqliteFixStore, BatchesByInterval) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.batch_rows = 1000;
  o.batch_interval = std::chrono::milliseconds(50);
  std::atomic<int> committed{0};
  o.on_row_committed = [&](double seconds) {
    EXPECT_GE(seconds, 0.0);
    ++committed;
  };
  SqliteFixStore store(db.path(), o);
  store.append(row("v", 1));
  store.append(row("v", 2));
  for (int i = 0; i < 300 && store.stored() < 2; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_EQ(store.stored(), 2u);
  EXPECT_EQ(committed.load(), 2);
}

TEST(SqliteFixStore, DuplicateVehicleSeqKeepsTheFirstRow) {
  TempDb db;
  SqliteFixStore store(db.path());
  store.append(row("a", 1, "valid"));
  store.append(row("a", 1, "failed"));  // same batch
  store.append(row("b", 1, "valid"));   // other vehicle, same seq: a different row
  store.flush();
  store.append(row("a", 1, "excluded"));  // later batch
  store.flush();
  EXPECT_EQ(store.stored(), 2u);
  EXPECT_EQ(store.duplicates(), 2u);
  EXPECT_EQ(store.failed(), 0u);
  EXPECT_EQ(query(db.path(), "SELECT vehicle, status FROM fixes ORDER BY vehicle"), "a|valid\nb|valid\n");
}

TEST(SqliteFixStore, ReopenKeepsRowsAndDuplicates) {
  TempDb db;
  {
    SqliteFixStore store(db.path());
    for (std::uint64_t s = 1; s <= 5; ++s) store.append(row("v", s));
  }  // destructor flushes
  SqliteFixStore store(db.path());
  for (std::uint64_t s = 4; s <= 8; ++s) store.append(row("v", s));
  store.flush();
  EXPECT_EQ(store.stored(), 3u);
  EXPECT_EQ(store.duplicates(), 2u);
  EXPECT_EQ(query(db.path(), "SELECT count(*), min(seq), max(seq) FROM fixes"), "8|1|8\n");
}

TEST(SqliteFixStore, ConcurrentAppendersAndFlushers) {
  TempDb db;
  SqliteFixStoreOptions o;
  o.batch_rows = 64;
  o.max_queued_rows = 256;  // exercises back-pressure
  SqliteFixStore store(db.path(), o);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&store, t] {
      for (std::uint64_t s = 1; s <= 2000; ++s) {
        store.append(row("veh-" + std::to_string(t), s));
        if (s % 500 == 0) store.flush();
      }
    });
  for (auto& t : threads) t.join();
  store.flush();
  EXPECT_EQ(store.stored(), 8000u);
  EXPECT_EQ(store.queued(), 0u);
}

TEST(SqliteFixStore, UnwritablePathThrows) {
  EXPECT_THROW(SqliteFixStore("/nonexistent-dir/x/fixes.db"), std::runtime_error);
}

}  // namespace
}  // namespace urbantoll::store
