// Fixes held for the map-aided decoder's lag, as `solve` writes them and `serve` stores them: each
// new fix's revision (the segment decided for the epoch `lag` back) is applied to the held fix of
// that time, and a fix is released once `lag` newer ones followed it (or on flush).
#pragma once

#include <cstddef>
#include <deque>
#include <utility>

#include "gnss/map_aided/road_fix.hpp"
#include "gnss/solver/fix.hpp"
#include "gnss/solver/positioning_pipeline.hpp"

namespace urbantoll::service {

/// How many fixes wait for their revision: the decoder's lag with roads and decoder selection,
/// else 0 (nothing is ever revised).
inline std::size_t road_lag_epochs(const gnss::PipelineOptions& o, bool roads) {
  if (!roads || o.map_aided.selection != gnss::RoadSelectionRule::Decoder) return 0;
  return o.map_aided.decoder.lag_epochs > 0 ? static_cast<std::size_t>(o.map_aided.decoder.lag_epochs) : 0;
}

/// At most `lag` fixes held (lag + 1 during push); `Tag` travels with each fix (what the caller
/// needs to release it: a sequence number, a store key). Released in arrival order.
template <class Tag>
class RevisedFixes {
 public:
  explicit RevisedFixes(std::size_t lag) : lag_(lag) {}

  /// Holds `fix`, applies its revision to the held fix it concerns, then calls
  /// release(gnss::Fix&, Tag&) for each fix beyond the lag, oldest first.
  template <class Release>
  void push(gnss::Fix fix, Tag tag, Release&& release) {
    held_.push_back({std::move(fix), std::move(tag)});
    const gnss::RoadRevision& rev = held_.back().fix.road_revision;
    for (Held& h : held_)
      if (gnss::apply_road_revision(rev, h.fix)) break;
    while (held_.size() > lag_) release_oldest(release);
  }

  /// Releases every held fix, oldest first, with the decisions made so far.
  template <class Release>
  void flush(Release&& release) {
    while (!held_.empty()) release_oldest(release);
  }

  std::size_t size() const { return held_.size(); }
  bool empty() const { return held_.empty(); }
  std::size_t lag() const { return lag_; }

 private:
  struct Held {
    gnss::Fix fix;
    Tag tag;
  };
  template <class Release>
  void release_oldest(Release& release) {
    Held h = std::move(held_.front());
    held_.pop_front();
    release(h.fix, h.tag);
  }

  std::size_t lag_;
  std::deque<Held> held_;
};

}  // namespace urbantoll::service
