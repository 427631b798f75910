// The fix store: where the server keeps every position it computed, keyed by (vehicle, seq).
// One interface, several back ends (SQLite now, PostgreSQL for the tolling deployment later).
#pragma once

#include <cstdint>
#include <string>

namespace urbantoll::store {

/// One row of the fixes table.
struct FixRecord {
  std::string vehicle;
  std::uint64_t seq = 0;
  int week = -1;
  double tow = 0.0;
  double x = 0.0, y = 0.0, z = 0.0;
  double lat = 0.0, lon = 0.0, h = 0.0;
  std::string status;  // gnss::to_string(FixStatus)
  std::string mode;    // gnss::to_string(SolveMode)
  double hpl = 0.0, vpl = 0.0;
  int nsat = 0;          // satellites used
  std::string excluded;  // space-separated satellite ids
};

/// Asynchronous fix sink. append() may be called from any thread; rows are written in batches.
/// A row whose (vehicle, seq) is already stored is ignored: the first fix of an epoch wins.
class FixStore {
 public:
  virtual ~FixStore() = default;
  /// Queues a row; returns at once (blocks only when the back end is far behind).
  virtual void append(FixRecord record) = 0;
  /// Returns once every row appended before the call is committed (or has failed).
  virtual void flush() = 0;
  /// Rows committed so far (duplicates not counted).
  virtual std::uint64_t stored() const = 0;
  /// Rows ignored because (vehicle, seq) was already stored.
  virtual std::uint64_t duplicates() const = 0;
  /// Rows that could not be written (database errors).
  virtual std::uint64_t failed() const = 0;
};

}  // namespace urbantoll::store
