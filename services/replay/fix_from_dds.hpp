// PositionFix (DDS) back into a gnss::Fix, so received fixes are written by the same FixWriter as
// `urbantoll solve`. Fields the topic does not carry (DOPs, clock, test statistic) stay zero;
// the road match (state, segment, along, lateral, margin) comes back.
#pragma once

#include <urbantoll.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "gnss/solver/position_engine.hpp"

namespace urbantoll::replay {

/// The road match comes back with `road_key` as its key: the topic names the segment
/// (segment_id), the caller numbers the names (SegmentNumbers).
gnss::Fix fix_from_dds(const dds::PositionFix& in, std::uint32_t road_key = 0);

/// Numbers segment ids in order of first appearance, for FixWriter::set_segment_names.
class SegmentNumbers {
 public:
  std::uint32_t key_of(const std::string& id);
  std::string_view name(std::uint32_t key) const {
    return key < names_.size() ? names_[key] : std::string_view();
  }

 private:
  std::vector<std::string> names_;
  std::unordered_map<std::string, std::uint32_t> keys_;
};

}  // namespace urbantoll::replay
