// The audit's questions over an AuditReader: which charges, how much per vehicle / zone / day, why
// a trip was charged (its fixes, path, crossings, evidence), whether the chains hold, how well the
// charged metres and money are backed. Plain results and their JSON; the CLI and HTTP API print them.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "audit/charge_detail.hpp"
#include "tolling/charging/charge_record.hpp"
#include "tolling/store/audit_reader.hpp"

namespace urbantoll::audit {

/// Bounds on what one question may return (the HTTP API serves many callers).
struct QueryLimits {
  /// Charge records per answer. 100000 is the reader's own default: a city's day of one zone.
  std::size_t max_charges = 100000;
  /// Fixes per explained trip: a 10 Hz unit for 5 h. A longer trip is cut and says so.
  std::size_t max_fixes = 180000;
  std::string validate() const;
};

/// Empty when the filters are well formed, else what is wrong, naming the parameter: a day that
/// is not a calendar date YYYY-MM-DD, an empty or over-long (> 256 bytes) or control-character id.
std::string validate_query(const store::ChargeQuery& query);

struct ChargeList {
  std::vector<charging::ChargeRecord> records;
  bool truncated = false;  // more matched than the limit
};
/// The charges matching `query` (its limit replaced by limits.max_charges). Throws
/// std::invalid_argument with validate_query's message on bad filters.
ChargeList list_charges(const store::AuditReader& reader, store::ChargeQuery query,
                        const QueryLimits& limits = {});

enum class TotalsBy { Vehicle, Zone, Day };
/// Sums per key (vehicle, zone, or UTC day of the start) and currency, sorted by key then currency.
struct Total {
  std::string key;
  std::string currency;
  std::uint64_t records = 0;
  double distance_m = 0.0;
  std::int64_t amount_minor = 0;
};
std::vector<Total> totals(std::span<const charging::ChargeRecord> records, TotalsBy by);
bool parse_totals_by(const std::string& name, TotalsBy& out);

/// One charge with its detail and its fixes (a range of TripExplanation::fixes).
struct ChargeExplanation {
  charging::ChargeRecord record;
  ChargeDetail detail;
  std::string detail_error;  // non-empty when detail_json could not be read (the detail is then empty)
  std::size_t first_fix = 0;
  std::size_t fix_count = 0;  // fixes with start_ns <= time_ns <= end_ns
};

struct TripExplanation {
  std::string vehicle;
  std::string trip;
  std::vector<ChargeExplanation> charges;  // by start, zone
  std::vector<store::FixRecord> fixes;     // the vehicle's fixes from the first start to the last end
  bool fixes_truncated = false;
  store::ChainVerdict chain;  // the vehicle's chain
};
/// The trip's charges (of one zone when given), their fixes and the vehicle's chain verdict. No
/// charge found: `charges` empty. Throws std::invalid_argument on bad ids.
TripExplanation explain_trip(const store::AuditReader& reader, const std::string& vehicle,
                             const std::string& trip, const std::optional<std::string>& zone = std::nullopt,
                             const QueryLimits& limits = {});

/// Each vehicle's chain (one vehicle when given: its verdict even without records).
std::vector<store::ChainVerdict> verify_chains(const store::AuditReader& reader,
                                               const std::optional<std::string>& vehicle = std::nullopt);

/// Charged metres and money of one class (an evidence class or a status) within a group.
struct Share {
  std::string name;
  std::uint64_t records = 0;
  double distance_m = 0.0;
  std::int64_t amount_minor = 0;
  double distance_share = 0.0;  // of the group's metres (0 when the group has none)
  double amount_share = 0.0;    // of the group's amount
};
/// One zone (or "*" for all zones) in one currency; by_evidence lists every class (good,
/// degraded, bridged, entry), by_status every status, zero ones included.
struct IntegrityGroup {
  std::string zone;
  std::string currency;
  std::uint64_t records = 0;
  double distance_m = 0.0;
  std::int64_t amount_minor = 0;
  std::vector<Share> by_evidence;
  std::vector<Share> by_status;
};
struct IntegrityReport {
  std::vector<IntegrityGroup> groups;  // per zone then currency, then the "*" groups
  std::uint64_t records = 0;
  bool truncated = false;  // more records than limits.max_charges: the shares cover the first ones
};
IntegrityReport integrity(std::span<const charging::ChargeRecord> records, bool truncated = false);
IntegrityReport integrity(const store::AuditReader& reader, const QueryLimits& limits = {});

nlohmann::json to_json(const charging::ChargeRecord& record);
nlohmann::json to_json(const ChargeList& list);
nlohmann::json to_json(std::span<const Total> totals);
nlohmann::json to_json(const store::FixRecord& fix);
nlohmann::json to_json(const TripExplanation& explanation);
nlohmann::json to_json(const store::ChainVerdict& verdict);
nlohmann::json to_json(std::span<const store::ChainVerdict> verdicts);
nlohmann::json to_json(const IntegrityReport& report);

}  // namespace urbantoll::audit
