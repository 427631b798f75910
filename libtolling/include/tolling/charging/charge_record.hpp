// A charge: what one vehicle owes for one stretch of one trip inside one zone, with the evidence
// behind it. The record the charging emits, the store chains, the audit explains, charges.csv prints.
#pragma once

#include <cstdint>
#include <string>

namespace urbantoll::charging {

/// How well the charged metres are backed (docs/tolling.md, "Evidence"):
///  - good: every fix of the stretch meets the evidence thresholds (protection level, selection
///    margin, satellites used, trench LOS count);
///  - degraded: at least one fix of the stretch misses a threshold;
///  - bridged: metres inferred along the network path across a short gap without matched fixes;
///  - entry: a flat entry (cordon) fee, distance 0.
enum class Evidence { Good, Degraded, Bridged, Entry };
const char* to_string(Evidence e);
/// Inverse of to_string; false for an unknown name.
bool parse_evidence(const std::string& name, Evidence& out);

/// What happens to a charge (the operator's policy for degraded evidence, daily caps):
///  - charged: billed as computed;
///  - lower_bound: degraded metres billed at a conservative lower bound (the policy says how);
///  - held: not billed, the trip waits for review;
///  - capped: amount reduced (possibly to 0) by a daily cap.
enum class ChargeStatus { Charged, LowerBound, Held, Capped };
const char* to_string(ChargeStatus s);
bool parse_charge_status(const std::string& name, ChargeStatus& out);

struct ChargeRecord {
  std::string vehicle;
  std::string zone;               // the zone's id in the zones file
  std::string trip;               // the trip's id: ISO 8601 UTC of its first fix ("2026-03-02T08:15:00Z")
  std::int64_t start_ns = 0;      // GPS time ns (FixRecord::time_ns's base) of the stretch's start
  std::int64_t end_ns = 0;        // and end
  double distance_m = 0.0;        // charged length along the matched road path inside the zone
  std::int64_t amount_minor = 0;  // money in minor units of `currency` (pence, cents)
  std::string currency;           // ISO 4217 ("GBP")
  Evidence evidence = Evidence::Good;
  ChargeStatus status = ChargeStatus::Charged;
  std::string band;  // the tariff band's id ("weekday-day"), "entry" for an entry fee
  std::string vehicle_class;
  /// Explanation, JSON text: {"fixes": n, "path": [{"segment": id, "from_m": a, "to_m": b}],
  /// "crossings": [{"kind": "enter"|"exit", "t_ns": t, "lat": deg, "lon": deg}], "gaps": [...],
  /// "evidence": {counts per failed criterion}}. Written by the charging; read by the audit.
  std::string detail_json;
  /// Filled by the store: the record's place in its vehicle's hash chain (1-based), the previous
  /// record's hash (64 zero hex digits for the first) and this record's SHA-256, hex.
  std::uint64_t chain_index = 0;
  std::string prev_hash;
  std::string hash;
};

}  // namespace urbantoll::charging
