// FixStore on SQLite: WAL journal, synchronous=NORMAL, one prepared INSERT, rows committed by a
// writer thread as soon as it is free (group commit), in transactions of at most `batch_rows`,
// each row at the latest `max_commit_delay` after it was appended; failed commits retried.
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
#include <vector>

#include "tolling/store/fix_store.hpp"
#include "tolling/store/writer_options.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace urbantoll::store {

/// The batching writer's options (writer_options.hpp), plus SQLite's size limit. On a duplicate,
/// on_committed's `stored` carries the columns of the row already there with the appended
/// record's epoch_sent_time_s; on_error's message names the database and the SQLite error.
struct SqliteFixStoreOptions : WriterOptions<FixRecord> {
  /// SQLite max_page_count (0 = SQLite's default): a size limit, tests use it as a full disk.
  std::uint64_t max_pages = 0;
};

class SqliteFixStore final : public FixStore {
 public:
  /// Opens (creates) the database, checks it (`PRAGMA quick_check`: a corrupt file throws, naming
  /// the file and the first problem), creates or migrates the schema (PRAGMA user_version; version
  /// 1, the (vehicle, seq) table of earlier releases, version 2, without the road columns, and
  /// version 3, without the charges table, are migrated in place to version 4); throws
  /// std::runtime_error on failure.
  explicit SqliteFixStore(const std::string& path, SqliteFixStoreOptions options = {});
  ~SqliteFixStore() override;  // flushes (bounded by give_up_after), stops the writer, closes
  SqliteFixStore(const SqliteFixStore&) = delete;
  SqliteFixStore& operator=(const SqliteFixStore&) = delete;

  std::uint64_t append(FixRecord record) override;
  std::uint64_t answered() const override;
  bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) override;
  std::uint64_t stored() const override;
  std::uint64_t duplicates() const override;
  std::uint64_t failed() const override;
  StoreHealth health() const override;
  /// Counted at open.
  const StoreSummary& summary_at_open() const { return summary_; }
  /// Sets SQLite's max_page_count on the writer's connection (executed by the writer thread, between
  /// transactions; returns once applied). A failing writer retries at once afterwards: a test fills
  /// the database (max_pages small), then raises the limit and sees every queued row committed.
  void set_max_pages(std::uint64_t pages);

 private:
  struct Pending {
    FixRecord record;
    std::chrono::steady_clock::time_point enqueued;
    bool inserted = false;  // result of the last attempt
  };
  struct DbCloser {
    void operator()(sqlite3* db) const;
  };
  struct StmtFinalizer {
    void operator()(sqlite3_stmt* s) const;
  };
  using Stmt = std::unique_ptr<sqlite3_stmt, StmtFinalizer>;
  using Lock = std::unique_lock<std::mutex>;

  // Open (constructor).
  void open_checked();
  void read_summary();
  Stmt prepare(const char* sql) const;
  void exec(const char* sql) const;
  std::int64_t query_int(const char* sql) const;
  // Writer thread.
  void run();
  bool wait_for_work(Lock& lock);
  void linger(Lock& lock);
  void apply_max_pages(Lock& lock);
  void top_up_batch();
  int write_batch();
  int step(sqlite3_stmt* stmt);
  int step_sql_once(const std::string& sql);
  int insert_row(Pending& p);
  int read_existing(const FixRecord& appended);
  void on_success(Lock& lock);
  void on_failure(Lock& lock);
  void give_up(Lock& lock);
  std::string error_text(int rc) const;

  std::string path_;
  SqliteFixStoreOptions options_;
  StoreSummary summary_;
  std::unique_ptr<sqlite3, DbCloser> db_;
  Stmt insert_, select_, begin_, commit_, rollback_;
  mutable std::mutex mutex_;
  std::condition_variable work_cv_;   // writer waits for rows / stop / a pragma request
  std::condition_variable space_cv_;  // append waits for room
  std::condition_variable done_cv_;   // flush and set_max_pages wait for the writer
  std::deque<Pending> queue_;         // appended, not yet taken by the writer
  // Writer-owned batch (taken from the queue's front, kept across failed attempts); its size and
  // oldest time are mirrored under the mutex for health() and back-pressure.
  std::vector<Pending> batch_;
  std::vector<FixRecord> existing_;  // read back for the duplicates of the current attempt
  std::size_t in_flight_ = 0;
  std::chrono::steady_clock::time_point in_flight_oldest_{};
  std::uint64_t appended_ = 0;
  std::uint64_t processed_ = 0;  // rows committed (or known duplicates), in append order
  std::uint64_t stored_ = 0, duplicates_ = 0, failed_ = 0;
  StoreHealth health_;
  std::uint64_t failures_in_row_ = 0;
  std::chrono::milliseconds backoff_{0};
  std::chrono::steady_clock::time_point retry_at_{};
  std::string attempt_error_;  // writer-only: the message of the failed statement
  std::size_t flush_waiters_ = 0;
  std::uint64_t pages_requested_ = 0, pages_applied_ = 0;  // set_max_pages handshake
  std::uint64_t max_pages_request_ = 0;
  bool stop_ = false;
  std::thread writer_;
};

}  // namespace urbantoll::store
