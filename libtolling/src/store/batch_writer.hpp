// The writer thread shared by the batching stores: appended rows queue up, the writer takes up to
// batch_rows of them into one all-or-nothing transaction (a back end's function), retries a failed
// one with back-off, calls on_committed per row in append order, and gives up only at shutdown.
#pragma once

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "tolling/store/fix_store.hpp"
#include "tolling/store/writer_options.hpp"

namespace urbantoll::store {

template <class Record>
struct PendingRow {
  Record record;  // the back end may complete it (a charge's chain fields)
  std::chrono::steady_clock::time_point enqueued;
  bool inserted = false;  // result of the last attempt
};

template <class Record>
class BatchWriter {
 public:
  using Clock = std::chrono::steady_clock;
  using Batch = std::vector<PendingRow<Record>>;
  /// Writes the batch in one transaction: true when committed (each row's `inserted` set, and for
  /// each duplicate, in batch order, its stored row pushed to `existing` when `want_existing`);
  /// false after rolling back, with the message in `error`.
  using WriteFn = std::function<bool(Batch& batch, bool want_existing, std::vector<Record>& existing,
                                     std::string& error)>;

  BatchWriter(std::string name, WriterOptions<Record> options, WriteFn write)
      : name_(std::move(name)), options_(std::move(options)), write_(std::move(write)) {
    const std::string why = options_.validate();
    if (!why.empty()) throw std::invalid_argument(name_ + ": options: " + why);
    // Reserved once so the hot path does not allocate (a batch of the default size fits).
    batch_.reserve(std::min<std::size_t>(options_.batch_rows, 4096));
  }
  ~BatchWriter() { stop(); }
  BatchWriter(const BatchWriter&) = delete;
  BatchWriter& operator=(const BatchWriter&) = delete;

  void start() {
    thread_ = std::thread([this] { run(); });
  }
  /// Flushes (bounded by give_up_after), then stops the thread; rows still failing are given up.
  void stop() {
    if (!thread_.joinable()) return;
    flush(options_.give_up_after);
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    work_cv_.notify_all();
    space_cv_.notify_all();
    done_cv_.notify_all();
    thread_.join();
  }

  std::uint64_t append(Record record) {
    Lock lock(mutex_);
    space_cv_.wait(lock, [&] { return queue_.size() + in_flight_ < options_.max_queued_rows || stop_; });
    if (stop_) {
      ++failed_;
      return 0;
    }
    const bool was_empty = queue_.empty();
    queue_.push_back({std::move(record), Clock::now()});
    ++appended_;
    if (was_empty || queue_.size() >= options_.batch_rows) work_cv_.notify_one();
    return appended_;
  }

  bool flush(std::chrono::milliseconds timeout) {
    Lock lock(mutex_);
    const std::uint64_t target = appended_;
    const auto done = [&] { return processed_ >= target; };
    if (done()) return true;
    if (std::this_thread::get_id() == thread_.get_id()) return false;  // from a callback
    ++flush_waiters_;                                                  // ends a linger
    work_cv_.notify_one();
    bool ok = true;
    if (timeout >= std::chrono::hours(24 * 365))  // a deadline that far may overflow
      done_cv_.wait(lock, done);
    else
      ok = done_cv_.wait_for(lock, timeout, done);
    --flush_waiters_;
    return ok;
  }

  std::uint64_t answered() const { return locked(processed_); }
  std::uint64_t stored() const { return locked(stored_); }
  std::uint64_t duplicates() const { return locked(duplicates_); }
  std::uint64_t failed() const { return locked(failed_); }
  StoreHealth health() const {
    std::lock_guard lock(mutex_);
    StoreHealth h = health_;
    h.queued = queue_.size() + in_flight_;
    if (in_flight_ > 0)
      h.oldest_queued_s = seconds_since(in_flight_oldest_, Clock::now());
    else if (!queue_.empty())
      h.oldest_queued_s = seconds_since(queue_.front().enqueued, Clock::now());
    return h;
  }

 private:
  using Lock = std::unique_lock<std::mutex>;

  static double seconds_since(Clock::time_point t, Clock::time_point now) {
    return std::chrono::duration<double>(now - t).count();
  }
  std::uint64_t locked(const std::uint64_t& v) const {
    std::lock_guard lock(mutex_);
    return v;
  }

  void run() {
    Lock lock(mutex_);
    while (wait_for_work(lock)) {
      if (batch_.empty()) linger(lock);
      top_up_batch();
      lock.unlock();
      existing_.clear();
      std::string error;
      const bool ok = write_(batch_, static_cast<bool>(options_.on_committed), existing_, error);
      lock.lock();
      if (ok)
        on_success(lock);
      else
        on_failure(lock, error);
    }
  }

  bool wait_for_work(Lock& lock) {
    for (;;) {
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

  void linger(Lock& lock) {
    if (options_.linger <= std::chrono::milliseconds(0) || queue_.empty()) return;
    const auto deadline = queue_.front().enqueued + options_.linger;
    work_cv_.wait_until(lock, deadline,
                        [&] { return queue_.size() >= options_.batch_rows || stop_ || flush_waiters_ > 0; });
  }

  void top_up_batch() {
    while (batch_.size() < options_.batch_rows && !queue_.empty()) {
      batch_.push_back(std::move(queue_.front()));
      queue_.pop_front();
    }
    in_flight_ = batch_.size();
    if (!batch_.empty()) in_flight_oldest_ = batch_.front().enqueued;
  }

  // Callbacks first (outside the mutex, in append order), then the counters: when flush() returns
  // true, every callback of the flushed rows has run.
  void on_success(Lock& lock) {
    lock.unlock();
    std::uint64_t inserted = 0;
    for (const auto& p : batch_) inserted += p.inserted ? 1 : 0;
    if (options_.on_committed) {
      const auto now = Clock::now();
      std::size_t k = 0;
      for (const auto& p : batch_) {
        const bool have_existing = !p.inserted && k < existing_.size();
        options_.on_committed(have_existing ? existing_[k++] : p.record, p.inserted,
                              seconds_since(p.enqueued, now));
      }
    }
    if (failures_in_row_ > 0 && options_.on_error)
      options_.on_error(name_ + ": commits recovered after " + std::to_string(failures_in_row_) +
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

  void on_failure(Lock& lock, const std::string& error) {
    ++failures_in_row_;
    ++health_.commit_failures;
    health_.healthy = false;
    health_.last_error = error;
    backoff_ = failures_in_row_ == 1 ? options_.retry_initial : std::min(backoff_ * 2, options_.retry_max);
    retry_at_ = Clock::now() + backoff_;
    if (!options_.on_error) return;
    const std::string msg = error + "; " + std::to_string(in_flight_ + queue_.size()) +
                            " rows kept, retry in " + std::to_string(backoff_.count()) + " ms";
    lock.unlock();
    options_.on_error(msg);
    lock.lock();
  }

  void give_up(Lock& lock) {
    const std::size_t n = batch_.size() + queue_.size();
    failed_ += n;
    batch_.clear();
    queue_.clear();
    in_flight_ = 0;
    done_cv_.notify_all();
    space_cv_.notify_all();
    if (n == 0 || !options_.on_error) return;
    const std::string msg = name_ + ": gave up " + std::to_string(n) +
                            " rows at shutdown (last error: " + health_.last_error + ")";
    lock.unlock();
    options_.on_error(msg);
    lock.lock();
  }

  std::string name_;
  WriterOptions<Record> options_;
  WriteFn write_;
  mutable std::mutex mutex_;
  std::condition_variable work_cv_, space_cv_, done_cv_;
  std::deque<PendingRow<Record>> queue_;
  Batch batch_;                   // writer-owned, kept across failed attempts
  std::vector<Record> existing_;  // stored rows of the current batch's duplicates
  std::size_t in_flight_ = 0;
  Clock::time_point in_flight_oldest_{};
  std::uint64_t appended_ = 0, processed_ = 0, stored_ = 0, duplicates_ = 0, failed_ = 0;
  StoreHealth health_;
  std::uint64_t failures_in_row_ = 0;
  std::chrono::milliseconds backoff_{0};
  Clock::time_point retry_at_{};
  std::size_t flush_waiters_ = 0;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace urbantoll::store
