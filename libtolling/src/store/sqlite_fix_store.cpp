#include "tolling/store/sqlite_fix_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <stdexcept>
#include <utility>

namespace urbantoll::store {
namespace {

constexpr const char* kSchema =
    "CREATE TABLE IF NOT EXISTS fixes("
    "vehicle TEXT NOT NULL, seq INTEGER NOT NULL, week INTEGER, tow REAL, x REAL, y REAL, z REAL, "
    "lat REAL, lon REAL, h REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, nsat INTEGER, excluded TEXT, "
    "PRIMARY KEY(vehicle, seq))";
// First write wins: a re-sent epoch (replay restarted, server restarted) keeps its original fix.
constexpr const char* kInsert =
    "INSERT INTO fixes(vehicle, seq, week, tow, x, y, z, lat, lon, h, status, mode, hpl, vpl, nsat, "
    "excluded) "
    "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16) "
    "ON CONFLICT(vehicle, seq) DO NOTHING";

}  // namespace

void SqliteFixStore::DbCloser::operator()(sqlite3* db) const { sqlite3_close(db); }
void SqliteFixStore::StmtFinalizer::operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }

SqliteFixStore::SqliteFixStore(const std::string& path, SqliteFixStoreOptions options)
    : options_(std::move(options)) {
  if (options_.batch_rows == 0) options_.batch_rows = 1;
  sqlite3* db = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  db_.reset(db);  // closed even when open failed
  if (rc != SQLITE_OK) throw std::runtime_error("cannot open " + path + ": " + sqlite3_errmsg(db));
  sqlite3_busy_timeout(db, 5000);
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=NORMAL");
  exec(kSchema);
  sqlite3_stmt* stmt = nullptr;
  if (sqlite3_prepare_v3(db, kInsert, -1, SQLITE_PREPARE_PERSISTENT, &stmt, nullptr) != SQLITE_OK)
    throw std::runtime_error(std::string("cannot prepare insert: ") + sqlite3_errmsg(db));
  insert_.reset(stmt);
  writer_ = std::thread([this] { run(); });
}

SqliteFixStore::~SqliteFixStore() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  writer_.join();  // the writer drains the queue before it returns
}

void SqliteFixStore::exec(const char* sql) {
  char* err = nullptr;
  if (sqlite3_exec(db_.get(), sql, nullptr, nullptr, &err) != SQLITE_OK) {
    std::string msg = err ? err : "unknown error";
    sqlite3_free(err);
    throw std::runtime_error(std::string("sqlite: ") + sql + ": " + msg);
  }
}

void SqliteFixStore::append(FixRecord record) {
  std::unique_lock lock(mutex_);
  space_cv_.wait(lock, [&] { return queue_.size() < options_.max_queued_rows || stop_; });
  queue_.push_back({std::move(record), std::chrono::steady_clock::now()});
  ++appended_;
  if (queue_.size() >= options_.batch_rows) work_cv_.notify_one();
}

void SqliteFixStore::flush() {
  std::unique_lock lock(mutex_);
  const std::uint64_t target = appended_;
  flush_target_ = std::max(flush_target_, target);
  work_cv_.notify_one();
  done_cv_.wait(lock, [&] { return processed_ >= target; });
}

std::uint64_t SqliteFixStore::stored() const {
  std::lock_guard lock(mutex_);
  return stored_;
}
std::uint64_t SqliteFixStore::duplicates() const {
  std::lock_guard lock(mutex_);
  return duplicates_;
}
std::uint64_t SqliteFixStore::failed() const {
  std::lock_guard lock(mutex_);
  return failed_;
}
std::size_t SqliteFixStore::queued() const {
  std::lock_guard lock(mutex_);
  return queue_.size();
}

void SqliteFixStore::run() {
  std::deque<Pending> batch;
  std::unique_lock lock(mutex_);
  for (;;) {
    // Wait for a full batch, the batch interval after the oldest row, a flush, or stop.
    if (queue_.empty()) {
      work_cv_.wait(lock, [&] { return !queue_.empty() || stop_; });
      if (queue_.empty() && stop_) return;
    }
    const auto deadline = queue_.front().enqueued + options_.batch_interval;
    work_cv_.wait_until(lock, deadline, [&] {
      return queue_.size() >= options_.batch_rows || processed_ < flush_target_ || stop_;
    });
    const std::size_t n = std::min(queue_.size(), options_.batch_rows);
    for (std::size_t i = 0; i < n; ++i) {
      batch.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    space_cv_.notify_all();
    lock.unlock();
    write_batch(batch);
    lock.lock();
    done_cv_.notify_all();
  }
}

void SqliteFixStore::write_batch(std::deque<Pending>& batch) {
  std::uint64_t ok = 0, dup = 0, bad = 0;
  sqlite3* db = db_.get();
  sqlite3_stmt* st = insert_.get();
  const bool in_tx = sqlite3_exec(db, "BEGIN", nullptr, nullptr, nullptr) == SQLITE_OK;
  for (auto& p : batch) {
    const FixRecord& r = p.record;
    sqlite3_reset(st);
    sqlite3_bind_text(st, 1, r.vehicle.data(), static_cast<int>(r.vehicle.size()), SQLITE_STATIC);
    sqlite3_bind_int64(st, 2, static_cast<sqlite3_int64>(r.seq));
    sqlite3_bind_int(st, 3, r.week);
    sqlite3_bind_double(st, 4, r.tow);
    sqlite3_bind_double(st, 5, r.x);
    sqlite3_bind_double(st, 6, r.y);
    sqlite3_bind_double(st, 7, r.z);
    sqlite3_bind_double(st, 8, r.lat);
    sqlite3_bind_double(st, 9, r.lon);
    sqlite3_bind_double(st, 10, r.h);
    sqlite3_bind_text(st, 11, r.status.data(), static_cast<int>(r.status.size()), SQLITE_STATIC);
    sqlite3_bind_text(st, 12, r.mode.data(), static_cast<int>(r.mode.size()), SQLITE_STATIC);
    sqlite3_bind_double(st, 13, r.hpl);
    sqlite3_bind_double(st, 14, r.vpl);
    sqlite3_bind_int(st, 15, r.nsat);
    sqlite3_bind_text(st, 16, r.excluded.data(), static_cast<int>(r.excluded.size()), SQLITE_STATIC);
    if (sqlite3_step(st) == SQLITE_DONE)
      ++(sqlite3_changes(db) > 0 ? ok : dup);
    else
      ++bad;
  }
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  if (in_tx && sqlite3_exec(db, "COMMIT", nullptr, nullptr, nullptr) != SQLITE_OK) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    bad += ok + dup;
    ok = dup = 0;
  }
  if (options_.on_row_committed && ok > 0) {
    const auto now = std::chrono::steady_clock::now();
    for (const auto& p : batch)
      options_.on_row_committed(std::chrono::duration<double>(now - p.enqueued).count());
  }
  const std::uint64_t n = batch.size();
  batch.clear();
  std::lock_guard lock(mutex_);
  stored_ += ok;
  duplicates_ += dup;
  failed_ += bad;
  processed_ += n;
}

}  // namespace urbantoll::store
