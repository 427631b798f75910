// Options of a store's batching writer thread (every engine: SQLite fixes and charges, PostgreSQL
// fixes and charges): group commit, bounded delay, retry, back-pressure.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <string>

namespace urbantoll::store {

template <class Record>
struct WriterOptions {
  /// Rows per transaction at most.
  std::size_t batch_rows = 1000;
  /// The writer commits what is queued as soon as it is idle; `linger` lets an idle writer wait
  /// this long for more rows (0 = commit at once). A row is committed at the latest
  /// `max_commit_delay` after append() while the database accepts commits; must be <= 1 s.
  std::chrono::milliseconds linger{0};
  std::chrono::milliseconds max_commit_delay{1000};
  std::size_t max_queued_rows = 200000;  // append() blocks beyond this (back-pressure)
  /// A failed commit (a lost connection included: the next attempt reconnects) is retried after
  /// `retry_initial`, doubling up to `retry_max`.
  std::chrono::milliseconds retry_initial{50};
  std::chrono::milliseconds retry_max{2000};
  /// At destruction, rows still failing after this long are given up (counted in failed()).
  std::chrono::milliseconds give_up_after{10000};
  /// Called on the writer thread after each COMMIT, once per row, in append order: `stored` is the
  /// row as it is in the database (for a duplicate, the row that was already there), `inserted`
  /// false for a duplicate, `wait_s` the seconds from append() to commit.
  std::function<void(const Record& stored, bool inserted, double wait_s)> on_committed;
  /// Called on the writer thread for each failed attempt and once on recovery.
  std::function<void(const std::string& message)> on_error;

  /// Empty when valid, else what is wrong (the first problem).
  std::string validate() const {
    const auto ms = [](std::chrono::milliseconds d) { return std::to_string(d.count()) + " ms"; };
    using std::chrono::milliseconds;
    if (batch_rows < 1) return "batch_rows must be >= 1 (got 0)";
    if (max_commit_delay <= milliseconds(0) || max_commit_delay > milliseconds(1000))
      return "max_commit_delay must be in (0, 1000 ms] (got " + ms(max_commit_delay) + ")";
    if (linger < milliseconds(0) || linger > max_commit_delay)
      return "linger must be in [0, max_commit_delay] (got " + ms(linger) + ")";
    if (max_queued_rows < batch_rows)
      return "max_queued_rows (" + std::to_string(max_queued_rows) + ") must be >= batch_rows (" +
             std::to_string(batch_rows) + ")";
    if (retry_initial <= milliseconds(0)) return "retry_initial must be > 0 (got " + ms(retry_initial) + ")";
    if (retry_max < retry_initial)
      return "retry_max (" + ms(retry_max) + ") must be >= retry_initial (" + ms(retry_initial) + ")";
    if (give_up_after < milliseconds(0)) return "give_up_after must be >= 0 (got " + ms(give_up_after) + ")";
    return "";
  }
};

}  // namespace urbantoll::store
