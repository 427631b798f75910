// A charge's explanation as the charging writes it in ChargeRecord::detail_json: the road path
// pieces, the zone crossings, the gaps and the evidence counts, read back for the audit.
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace urbantoll::audit {

/// detail_json that is not what charge_record.hpp documents; the message names the JSON pointer.
class DetailError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A stretch of one matched road segment: arc lengths from the segment's from end [m].
struct PathPiece {
  std::string segment;
  double from_m = 0.0;
  double to_m = 0.0;
};

/// Where the trip crossed the zone's boundary.
struct Crossing {
  std::string kind;  // "enter" or "exit"
  std::int64_t t_ns = 0;
  double lat_deg = 0.0;
  double lon_deg = 0.0;
};

struct ChargeDetail {
  std::int64_t fixes = 0;  // fixes behind the charge
  std::vector<PathPiece> path;
  std::vector<Crossing> crossings;
  nlohmann::json gaps = nlohmann::json::array();        // as written (the charging owns their fields)
  std::map<std::string, std::int64_t> evidence_counts;  // per failed criterion
};

/// Parses detail_json; an empty text is an empty detail. Throws DetailError ("/path/2/to_m: not a
/// number") on malformed JSON or a documented member of the wrong type; unknown members are ignored.
ChargeDetail parse_charge_detail(const std::string& json_text);

nlohmann::json to_json(const ChargeDetail& detail);

}  // namespace urbantoll::audit
