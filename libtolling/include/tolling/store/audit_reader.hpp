// Read-only queries of the audit (charges by vehicle / zone / day, the fixes behind a charge, hash
// chain verification, evidence shares) on either engine; the audit CLI and HTTP API use only this.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "tolling/charging/charge_record.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::store {

struct ChargeQuery {
  std::optional<std::string> vehicle;
  std::optional<std::string> zone;
  std::optional<std::string> day;  // UTC day "YYYY-MM-DD" of the record's start
  std::optional<std::string> trip;
  std::size_t limit = 100000;  // at most this many records, ordered by vehicle, start_ns, zone
};

/// The verdict on one vehicle's chain: every record's hash recomputed from its columns and linked
/// to its predecessor; the first broken link named.
struct ChainVerdict {
  std::string vehicle;
  std::uint64_t records = 0;
  bool intact = true;
  std::uint64_t first_bad_index = 0;  // chain_index of the first record that fails, 0 when intact
  std::string reason;                 // "hash mismatch", "prev_hash does not link", "index gap"
};

class AuditReader {
 public:
  virtual ~AuditReader() = default;
  virtual std::vector<charging::ChargeRecord> charges(const ChargeQuery& query) const = 0;
  /// One vehicle's fixes with start_ns <= time_ns <= end_ns, in time order.
  virtual std::vector<FixRecord> fixes(const std::string& vehicle, std::int64_t start_ns,
                                       std::int64_t end_ns) const = 0;
  /// Vehicles with charges, sorted.
  virtual std::vector<std::string> vehicles() const = 0;
  virtual ChainVerdict verify_chain(const std::string& vehicle) const = 0;
};

}  // namespace urbantoll::store
