// The tamper-evident chain over one vehicle's charge records: each record's SHA-256 covers the
// previous record's hash and the record's canonical text (docs/store.md, "Hash chain").
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tolling/charging/charge_record.hpp"
#include "tolling/store/audit_reader.hpp"

namespace urbantoll::store {

/// prev_hash of a vehicle's first record: 64 zero hex digits.
const std::string& genesis_hash();

/// The record's columns in a fixed order, one per line (joined by '\n', no trailing newline):
/// vehicle, zone, trip, start_ns, end_ns, distance_m, amount_minor, currency, evidence, status,
/// band, vehicle_class, detail_json, chain_index. Integers in decimal, distance_m as "%.3f" (mm),
/// enums by their to_string names; in text fields '\\' is written "\\\\" and '\n' "\\n" (a field
/// cannot end a line early). prev_hash and hash are not part of it.
std::string canonical_text(const charging::ChargeRecord& r);

/// Lower-case hex SHA-256 (OpenSSL EVP) of `prev_hash + '\n' + canonical_text(r)`.
std::string chain_hash(const std::string& prev_hash, const charging::ChargeRecord& r);

/// Lower-case hex SHA-256 of arbitrary bytes.
std::string sha256_hex(const std::string& bytes);

/// Checks one vehicle's records, given in chain_index order: indices 1, 2, ... without gaps, each
/// prev_hash equal to its predecessor's hash (genesis for index 1), each hash recomputed. The
/// first failing record is named (for a gap: the first index after it).
ChainVerdict verify_chain_records(const std::string& vehicle,
                                  const std::vector<charging::ChargeRecord>& records);

}  // namespace urbantoll::store
