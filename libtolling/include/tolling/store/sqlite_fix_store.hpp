// FixStore on SQLite: WAL journal, synchronous=NORMAL, one prepared INSERT, rows committed by a
// writer thread in transactions of up to `batch_rows` rows or every `batch_interval`.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "tolling/store/fix_store.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace urbantoll::store {

struct SqliteFixStoreOptions {
  std::size_t batch_rows = 1000;
  std::chrono::milliseconds batch_interval{100};
  std::size_t max_queued_rows = 200000;  // append() blocks beyond this (back-pressure)
  /// Called on the writer thread for every committed row with the seconds from append() to commit.
  std::function<void(double)> on_row_committed;
};

class SqliteFixStore final : public FixStore {
 public:
  /// Opens (creates) the database and the fixes table; throws std::runtime_error on failure.
  explicit SqliteFixStore(const std::string& path, SqliteFixStoreOptions options = {});
  ~SqliteFixStore() override;  // flushes, stops the writer thread, closes the database
  SqliteFixStore(const SqliteFixStore&) = delete;
  SqliteFixStore& operator=(const SqliteFixStore&) = delete;

  void append(FixRecord record) override;
  void flush() override;
  std::uint64_t stored() const override;
  std::uint64_t duplicates() const override;
  std::uint64_t failed() const override;
  std::size_t queued() const;

 private:
  struct Pending {
    FixRecord record;
    std::chrono::steady_clock::time_point enqueued;
  };
  struct DbCloser {
    void operator()(sqlite3* db) const;
  };
  struct StmtFinalizer {
    void operator()(sqlite3_stmt* s) const;
  };

  void exec(const char* sql);
  void run();
  void write_batch(std::deque<Pending>& batch);

  SqliteFixStoreOptions options_;
  std::unique_ptr<sqlite3, DbCloser> db_;
  std::unique_ptr<sqlite3_stmt, StmtFinalizer> insert_;
  mutable std::mutex mutex_;
  std::condition_variable work_cv_;   // writer waits for rows / stop
  std::condition_variable space_cv_;  // append waits for room
  std::condition_variable done_cv_;   // flush waits for commits
  std::deque<Pending> queue_;
  std::uint64_t appended_ = 0;   // rows appended (under mutex_)
  std::uint64_t processed_ = 0;  // rows committed or failed (under mutex_)
  std::uint64_t stored_ = 0, duplicates_ = 0, failed_ = 0;
  std::uint64_t flush_target_ = 0;  // rows appended when the last flush() began
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace urbantoll::store
