// The fix store: where the server keeps every position it computed, keyed by (vehicle, epoch time).
// One interface, several back ends (SQLite now, PostgreSQL for the tolling deployment later).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

namespace urbantoll::store {

/// One row of the fixes table.
struct FixRecord {
  std::string vehicle;
  /// Epoch time in integer nanoseconds: GPS time since 1980-01-06 when the epoch has a GPS week,
  /// else the data-set stamp x 1e9. With `vehicle` the idempotency key: a vehicle is at one place
  /// at one instant, so a re-sent epoch (vehicle retry, server restart) maps to the same row even
  /// when its sequence number restarted (a reboot of the on-board unit).
  std::int64_t time_ns = 0;
  std::uint64_t seq = 0;  // the epoch's sequence number, as sent
  int week = -1;
  double tow = 0.0;
  double stamp = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
  double lat = 0.0, lon = 0.0, h = 0.0;
  double vel_e = 0.0, vel_n = 0.0, vel_u = 0.0;
  std::string status;  // gnss::to_string(FixStatus)
  std::string mode;    // gnss::to_string(SolveMode)
  double hpl = 0.0, vpl = 0.0;
  int nsat = 0;          // satellites used
  int nsat_in = 0;       // satellites in the epoch
  std::string excluded;  // space-separated satellite ids
  // Map-aided positioning (serve --roads); schema version 3.
  std::string road;     // gnss::to_string(RoadState), empty without roads
  std::string segment;  // the matched segment's id ("<way>:<k>"), empty unless matched
  double along_m = 0.0, lateral_m = 0.0, road_margin = 0.0;
  /// Not stored: travels with the row to the commit callback (the epoch's sent time, for latency).
  double epoch_sent_time_s = 0.0;
};

/// What the store holds, read at open (the server logs it at start: it knows what it stored).
struct StoreSummary {
  std::uint64_t rows = 0;
  std::uint64_t vehicles = 0;
  std::int64_t newest_time_ns = 0;  // 0 when empty
};

/// Health of the back end, read by the server's /metrics and /health.
struct StoreHealth {
  bool healthy = true;                // false while commits fail (rows are kept and retried)
  std::uint64_t commit_failures = 0;  // failed commit attempts so far (each is retried)
  std::string last_error;             // of the last failed attempt, empty when none
  std::size_t queued = 0;             // rows appended, not yet committed
  double oldest_queued_s = 0.0;       // age of the oldest queued row
};

/// Asynchronous fix sink. append() may be called from any thread; rows are written in batches.
/// A row whose (vehicle, time_ns) is already stored is not written again: the first fix of an
/// epoch wins. A failed commit is never dropped: the batch is rolled back and retried until it
/// commits (append() blocks when the queue is full, which pushes back to the readers).
class FixStore {
 public:
  virtual ~FixStore() = default;
  /// Queues a row; returns at once (blocks only when the back end is far behind or failing).
  /// Returns the row's ticket: once answered() reaches it, the row is committed and its commit
  /// callback has run.
  virtual std::uint64_t append(FixRecord record) = 0;
  /// Rows, in append order, whose commit is done (committed, duplicate, or given up).
  virtual std::uint64_t answered() const = 0;
  /// Returns true once every row appended before the call is committed; false if `timeout`
  /// passed first (the rows stay queued).
  virtual bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) = 0;
  /// Rows committed so far (duplicates not counted).
  virtual std::uint64_t stored() const = 0;
  /// Rows not written because (vehicle, time_ns) was already stored.
  virtual std::uint64_t duplicates() const = 0;
  /// Rows given up on (only at shutdown, when the back end still failed after the give-up delay).
  virtual std::uint64_t failed() const = 0;
  virtual StoreHealth health() const = 0;
};

}  // namespace urbantoll::store
