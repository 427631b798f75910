// What both audit readers share: the GPS-time range of a UTC day, and a chain verdict that also
// counts records whose evidence or status names are unknown (their hashed text cannot match).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "tolling/store/audit_reader.hpp"

namespace urbantoll::store {

/// [start_ns, end_ns) in GPS ns of the UTC day "YYYY-MM-DD" (leap seconds from libgnss); throws
/// std::invalid_argument naming the text when it is not a valid date.
void utc_day_range_ns(const std::string& day, std::int64_t& start_ns, std::int64_t& end_ns);

/// verify_chain_records, with `bad_names[i]` true for a record read with an unknown evidence or
/// status name (a hash mismatch at that record, unless an earlier record fails first).
ChainVerdict verify_read_chain(const std::string& vehicle, const std::vector<charging::ChargeRecord>& records,
                               const std::vector<bool>& bad_names);

}  // namespace urbantoll::store
