// SqliteFixStore: a writer thread group-commits queued fixes into a (vehicle, time_ns)-keyed table;
// failed commits are rolled back and retried with back-off, so a row is only ever lost at shutdown.
#include "tolling/store/sqlite_fix_store.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "sqlite_schema.hpp"

namespace urbantoll::store {
namespace {

using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

// Rows the batch vector holds before it grows: reserved once, so the hot path does not allocate.
constexpr std::size_t kBatchReserve = 4096;
// flush() timeouts beyond this wait without a deadline (a deadline this far away may overflow).
constexpr auto kForever = std::chrono::hours(24 * 365);

// First write wins: a re-sent epoch (vehicle retry, server restart) keeps its original fix.
constexpr const char* kInsert =
    "INSERT INTO fixes(vehicle, time_ns, seq, week, tow, stamp, x, y, z, lat, lon, h, vel_e, vel_n, "
    "vel_u, status, mode, hpl, vpl, nsat, nsat_in, excluded, road, segment, along_m, lateral_m, "
    "road_margin) "
    "VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16, ?17, ?18, ?19, ?20, "
    "?21, ?22, ?23, ?24, ?25, ?26, ?27) ON CONFLICT(vehicle, time_ns) DO NOTHING";
constexpr const char* kSelect =
    "SELECT seq, week, tow, stamp, x, y, z, lat, lon, h, vel_e, vel_n, vel_u, status, mode, hpl, vpl, "
    "nsat, nsat_in, excluded, road, segment, along_m, lateral_m, road_margin FROM fixes "
    "WHERE vehicle = ?1 AND time_ns = ?2";

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("SqliteFixStoreOptions: " + what);
}

void validate(const SqliteFixStoreOptions& o) {
  const std::string why = o.validate();
  require(why.empty(), why);
}

void bind_text(sqlite3_stmt* st, int col, const std::string& s) {
  sqlite3_bind_text(st, col, s.data(), static_cast<int>(s.size()), SQLITE_STATIC);
}

/// NULL for an empty string (a fix without roads has no road state).
void bind_optional_text(sqlite3_stmt* st, int col, const std::string& s) {
  if (s.empty())
    sqlite3_bind_null(st, col);
  else
    bind_text(st, col, s);
}

double seconds_since(Clock::time_point t, Clock::time_point now) {
  return std::chrono::duration<double>(now - t).count();
}

}  // namespace

void SqliteFixStore::DbCloser::operator()(sqlite3* db) const { sqlite3_close(db); }
void SqliteFixStore::StmtFinalizer::operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }

// ---------------------------------------------------------------------------------------------
// Open

SqliteFixStore::SqliteFixStore(const std::string& path, SqliteFixStoreOptions options)
    : path_(path), options_(std::move(options)) {
  validate(options_);
  open_checked();
  migrate_sqlite_schema(db_.get(), path_);
  read_summary();
  insert_ = prepare(kInsert);
  select_ = prepare(kSelect);
  begin_ = prepare("BEGIN IMMEDIATE");
  commit_ = prepare("COMMIT");
  rollback_ = prepare("ROLLBACK");
  batch_.reserve(std::min(options_.batch_rows, kBatchReserve));
  writer_ = std::thread([this] { run(); });
}

void SqliteFixStore::open_checked() {
  db_.reset(open_sqlite_checked(path_, false).release());
  if (options_.max_pages > 0) exec(("PRAGMA max_page_count=" + std::to_string(options_.max_pages)).c_str());
}

void SqliteFixStore::read_summary() {
  Stmt st = prepare("SELECT count(*), count(DISTINCT vehicle), coalesce(max(time_ns), 0) FROM fixes");
  if (sqlite3_step(st.get()) != SQLITE_ROW)
    throw std::runtime_error(path_ + ": cannot read the summary: " + sqlite3_errmsg(db_.get()));
  summary_.rows = static_cast<std::uint64_t>(sqlite3_column_int64(st.get(), 0));
  summary_.vehicles = static_cast<std::uint64_t>(sqlite3_column_int64(st.get(), 1));
  summary_.newest_time_ns = sqlite3_column_int64(st.get(), 2);
}

SqliteFixStore::Stmt SqliteFixStore::prepare(const char* sql) const {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v3(db_.get(), sql, -1, SQLITE_PREPARE_PERSISTENT, &st, nullptr) != SQLITE_OK)
    throw std::runtime_error(path_ + ": cannot prepare " + sql + ": " + sqlite3_errmsg(db_.get()));
  return Stmt(st);
}

void SqliteFixStore::exec(const char* sql) const {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_.get(), sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db_.get());
    sqlite3_free(err);
    throw std::runtime_error(path_ + ": " + sql + ": " + msg + " (" + sqlite_code_name(rc) + ")");
  }
}

std::int64_t SqliteFixStore::query_int(const char* sql) const {
  Stmt st = prepare(sql);
  const int rc = sqlite3_step(st.get());
  if (rc != SQLITE_ROW)
    throw std::runtime_error(path_ + ": " + sql + ": " + sqlite3_errmsg(db_.get()) + " (" +
                             sqlite_code_name(rc) + ")");
  return sqlite3_column_int64(st.get(), 0);
}

// ---------------------------------------------------------------------------------------------
// Callers' side

SqliteFixStore::~SqliteFixStore() {
  flush(options_.give_up_after);
  {
    std::lock_guard lock(mutex_);
    stop_ = true;  // the writer finishes its transaction, then gives up what is left
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  done_cv_.notify_all();
  writer_.join();
}

std::uint64_t SqliteFixStore::append(FixRecord record) {
  Lock lock(mutex_);
  space_cv_.wait(lock, [&] { return queue_.size() + in_flight_ < options_.max_queued_rows || stop_; });
  if (stop_) {  // only while the store is destroyed: the writer is gone
    ++failed_;
    return 0;
  }
  const bool was_empty = queue_.empty();
  queue_.push_back({std::move(record), Clock::now()});
  ++appended_;
  if (was_empty || queue_.size() >= options_.batch_rows) work_cv_.notify_one();
  return appended_;
}

std::uint64_t SqliteFixStore::answered() const {
  std::lock_guard lock(mutex_);
  return processed_;
}

bool SqliteFixStore::flush(std::chrono::milliseconds timeout) {
  Lock lock(mutex_);
  const std::uint64_t target = appended_;
  const auto done = [&] { return processed_ >= target; };
  if (done()) return true;
  if (std::this_thread::get_id() == writer_.get_id()) return false;  // from a callback: cannot wait
  ++flush_waiters_;                                                  // ends a linger
  work_cv_.notify_one();
  bool ok = true;
  if (timeout >= kForever)
    done_cv_.wait(lock, done);
  else
    ok = done_cv_.wait_for(lock, timeout, done);
  --flush_waiters_;
  return ok;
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

StoreHealth SqliteFixStore::health() const {
  std::lock_guard lock(mutex_);
  StoreHealth h = health_;
  h.queued = queue_.size() + in_flight_;
  if (in_flight_ > 0)
    h.oldest_queued_s = seconds_since(in_flight_oldest_, Clock::now());
  else if (!queue_.empty())
    h.oldest_queued_s = seconds_since(queue_.front().enqueued, Clock::now());
  return h;
}

void SqliteFixStore::set_max_pages(std::uint64_t pages) {
  const std::string sql = "PRAGMA max_page_count=" + std::to_string(pages);
  if (std::this_thread::get_id() == writer_.get_id()) {  // from a callback: between transactions
    sqlite3_exec(db_.get(), sql.c_str(), nullptr, nullptr, nullptr);
    return;
  }
  Lock lock(mutex_);
  max_pages_request_ = pages;
  const std::uint64_t ticket = ++pages_requested_;
  work_cv_.notify_one();
  done_cv_.wait(lock, [&] { return pages_applied_ >= ticket || stop_; });
}

// ---------------------------------------------------------------------------------------------
// Writer thread

void SqliteFixStore::run() {
  Lock lock(mutex_);
  while (wait_for_work(lock)) {
    if (batch_.empty()) linger(lock);
    top_up_batch();
    lock.unlock();
    const int rc = write_batch();
    lock.lock();
    if (rc == SQLITE_OK)
      on_success(lock);
    else
      on_failure(lock);
  }
}

// Waits until there is something to commit (new rows, or a failed batch whose back-off expired);
// applies set_max_pages() requests meanwhile. Returns false when the store stops.
bool SqliteFixStore::wait_for_work(Lock& lock) {
  for (;;) {
    if (pages_requested_ != pages_applied_) {
      apply_max_pages(lock);
      continue;
    }
    if (stop_) {
      give_up(lock);
      return false;
    }
    if (failures_in_row_ > 0) {
      if (Clock::now() >= retry_at_) return true;
      work_cv_.wait_until(lock, retry_at_);
      continue;
    }
    if (!queue_.empty()) return true;
    work_cv_.wait(lock);
  }
}

// An idle writer may wait `linger` (counted from the oldest queued row) for a fuller transaction;
// with linger <= max_commit_delay, a row waits at most one transaction plus the linger.
void SqliteFixStore::linger(Lock& lock) {
  if (options_.linger <= milliseconds(0) || queue_.empty()) return;
  const auto deadline = queue_.front().enqueued + options_.linger;
  work_cv_.wait_until(lock, deadline, [&] {
    return queue_.size() >= options_.batch_rows || stop_ || flush_waiters_ > 0 ||
           pages_requested_ != pages_applied_;
  });
}

void SqliteFixStore::apply_max_pages(Lock& lock) {
  const std::uint64_t ticket = pages_requested_;
  const std::string sql = "PRAGMA max_page_count=" + std::to_string(max_pages_request_);
  lock.unlock();
  const int rc = step_sql_once(sql);
  lock.lock();
  pages_applied_ = ticket;
  retry_at_ = Clock::now();  // a batch that failed for lack of room is retried at once
  done_cv_.notify_all();
  if (rc != SQLITE_OK) {
    const std::string msg = path_ + ": " + sql + ": " + attempt_error_;
    lock.unlock();
    if (options_.on_error) options_.on_error(msg);
    lock.lock();
  }
}

int SqliteFixStore::step_sql_once(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_.get(), sql.c_str(), nullptr, nullptr, &err);
  attempt_error_ = err ? err : "";
  sqlite3_free(err);
  return rc;
}

void SqliteFixStore::top_up_batch() {
  while (batch_.size() < options_.batch_rows && !queue_.empty()) {
    batch_.push_back(std::move(queue_.front()));
    queue_.pop_front();
  }
  in_flight_ = batch_.size();
  if (!batch_.empty()) in_flight_oldest_ = batch_.front().enqueued;
}

// One transaction for the whole batch; on any failure it is rolled back and the batch kept.
int SqliteFixStore::write_batch() {
  existing_.clear();
  int rc = step(begin_.get());
  for (std::size_t i = 0; rc == SQLITE_OK && i < batch_.size(); ++i) rc = insert_row(batch_[i]);
  sqlite3_clear_bindings(insert_.get());  // the bound strings live in batch_
  sqlite3_clear_bindings(select_.get());
  if (rc == SQLITE_OK) rc = step(commit_.get());
  if (rc != SQLITE_OK && !sqlite3_get_autocommit(db_.get())) {
    const std::string error = attempt_error_;
    step(rollback_.get());
    attempt_error_ = error;
  }
  return rc;
}

// Steps a statement that returns no row; on failure keeps the message in attempt_error_.
int SqliteFixStore::step(sqlite3_stmt* stmt) {
  int rc = sqlite3_step(stmt);
  if (rc == SQLITE_DONE || rc == SQLITE_ROW)
    rc = SQLITE_OK;
  else
    attempt_error_ = error_text(rc);
  sqlite3_reset(stmt);
  return rc;
}

int SqliteFixStore::insert_row(Pending& p) {
  const FixRecord& r = p.record;
  sqlite3_stmt* st = insert_.get();
  bind_text(st, 1, r.vehicle);
  sqlite3_bind_int64(st, 2, r.time_ns);
  sqlite3_bind_int64(st, 3, static_cast<sqlite3_int64>(r.seq));
  sqlite3_bind_int(st, 4, r.week);
  const double reals[] = {r.tow, r.stamp, r.x, r.y, r.z, r.lat, r.lon, r.h, r.vel_e, r.vel_n, r.vel_u};
  int col = 5;
  for (const double v : reals) sqlite3_bind_double(st, col++, v);
  bind_text(st, 16, r.status);
  bind_text(st, 17, r.mode);
  sqlite3_bind_double(st, 18, r.hpl);
  sqlite3_bind_double(st, 19, r.vpl);
  sqlite3_bind_int(st, 20, r.nsat);
  sqlite3_bind_int(st, 21, r.nsat_in);
  bind_text(st, 22, r.excluded);
  bind_optional_text(st, 23, r.road);
  bind_text(st, 24, r.segment);
  sqlite3_bind_double(st, 25, r.along_m);
  sqlite3_bind_double(st, 26, r.lateral_m);
  sqlite3_bind_double(st, 27, r.road_margin);
  const int rc = step(st);
  if (rc != SQLITE_OK) return rc;
  p.inserted = sqlite3_changes(db_.get()) > 0;  // 0: DO NOTHING, the key was already stored
  return p.inserted || !options_.on_committed ? SQLITE_OK : read_existing(r);
}

// Reads the stored row of a duplicate (same connection and transaction: sees this batch's rows).
int SqliteFixStore::read_existing(const FixRecord& appended) {
  sqlite3_stmt* st = select_.get();
  bind_text(st, 1, appended.vehicle);
  sqlite3_bind_int64(st, 2, appended.time_ns);
  const int rc = sqlite3_step(st);
  if (rc != SQLITE_ROW && rc != SQLITE_DONE) return step(st);  // records the error, resets
  FixRecord& e = existing_.emplace_back(appended);
  if (rc == SQLITE_ROW) {
    e.seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, 0));
    e.week = sqlite3_column_int(st, 1);
    double* reals[] = {&e.tow, &e.stamp, &e.x,     &e.y,     &e.z,    &e.lat,
                       &e.lon, &e.h,     &e.vel_e, &e.vel_n, &e.vel_u};
    int col = 2;
    for (double* v : reals) *v = sqlite3_column_double(st, col++);
    e.status = sqlite_column_text(st, 13);
    e.mode = sqlite_column_text(st, 14);
    e.hpl = sqlite3_column_double(st, 15);
    e.vpl = sqlite3_column_double(st, 16);
    e.nsat = sqlite3_column_int(st, 17);
    e.nsat_in = sqlite3_column_int(st, 18);
    e.excluded = sqlite_column_text(st, 19);
    e.road = sqlite_column_text(st, 20);
    e.segment = sqlite_column_text(st, 21);
    e.along_m = sqlite3_column_double(st, 22);
    e.lateral_m = sqlite3_column_double(st, 23);
    e.road_margin = sqlite3_column_double(st, 24);
  }
  sqlite3_reset(st);
  return SQLITE_OK;
}

// Callbacks first (outside the mutex, in append order), then the counters: when flush() returns
// true, every callback of the flushed rows has run.
void SqliteFixStore::on_success(Lock& lock) {
  lock.unlock();
  std::uint64_t inserted = 0;
  for (const Pending& p : batch_) inserted += p.inserted ? 1 : 0;
  if (options_.on_committed) {
    const auto now = Clock::now();
    std::size_t k = 0;
    for (const Pending& p : batch_) {
      const double wait_s = seconds_since(p.enqueued, now);
      options_.on_committed(p.inserted ? p.record : existing_[k++], p.inserted, wait_s);
    }
  }
  if (failures_in_row_ > 0 && options_.on_error)
    options_.on_error(path_ + ": commits recovered after " + std::to_string(failures_in_row_) +
                      " failed attempts");
  lock.lock();
  stored_ += inserted;
  duplicates_ += batch_.size() - inserted;
  processed_ += batch_.size();
  batch_.clear();
  in_flight_ = 0;
  health_.healthy = true;
  failures_in_row_ = 0;
  done_cv_.notify_all();
  space_cv_.notify_all();
}

void SqliteFixStore::on_failure(Lock& lock) {
  ++failures_in_row_;
  ++health_.commit_failures;
  health_.healthy = false;
  health_.last_error = attempt_error_;
  backoff_ = failures_in_row_ == 1 ? options_.retry_initial : std::min(backoff_ * 2, options_.retry_max);
  retry_at_ = Clock::now() + backoff_;
  if (!options_.on_error) return;
  const std::string msg = attempt_error_ + "; " + std::to_string(in_flight_ + queue_.size()) +
                          " rows kept, retry in " + std::to_string(backoff_.count()) + " ms";
  lock.unlock();
  options_.on_error(msg);
  lock.lock();
}

// At shutdown: rows not committed by now are given up (the only place rows are ever dropped).
void SqliteFixStore::give_up(Lock& lock) {
  const std::size_t n = batch_.size() + queue_.size();
  failed_ += n;
  batch_.clear();
  queue_.clear();
  in_flight_ = 0;
  done_cv_.notify_all();
  space_cv_.notify_all();
  if (n == 0 || !options_.on_error) return;
  const std::string msg =
      path_ + ": gave up " + std::to_string(n) + " rows at shutdown (last error: " + health_.last_error + ")";
  lock.unlock();
  options_.on_error(msg);
  lock.lock();
}

std::string SqliteFixStore::error_text(int rc) const {
  std::string text = path_ + ": " + sqlite3_errmsg(db_.get()) + " (" + sqlite_code_name(rc);
  if (rc != (rc & 0xff)) text += ", extended " + std::to_string(rc);
  return text + ")";
}

}  // namespace urbantoll::store
