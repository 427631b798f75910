// The charge store: every charge record, chained per vehicle by SHA-256 (tamper-evident), written
// in batches beside the fixes; SQLite and PostgreSQL engines with the same schema.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

#include "tolling/charging/charge_record.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::store {

/// Asynchronous charge sink. append() from any thread; the store assigns chain_index, prev_hash
/// and hash (SHA-256 over prev_hash and the record's canonical text, docs/store.md "Hash
/// chain") in append order per vehicle, continuing the chain already stored. A record whose
/// (vehicle, trip, zone, start_ns, band, evidence) is already stored is not written again (a
/// re-run of the same data, a server restart re-charging a trip): idempotent.
class ChargeStore {
 public:
  virtual ~ChargeStore() = default;
  virtual void append(charging::ChargeRecord record) = 0;
  /// True once every record appended before the call is committed; false on timeout.
  virtual bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) = 0;
  virtual std::uint64_t stored() const = 0;      // records committed (duplicates not counted)
  virtual std::uint64_t duplicates() const = 0;  // records already stored
  virtual StoreHealth health() const = 0;
};

}  // namespace urbantoll::store
