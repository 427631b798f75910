// Per-receiver epoch ordering: time must advance, so a repeated or older epoch is refused and
// counted (the tracking filter and per-vehicle order depend on it).
#pragma once

#include "gnss/time/gnss_time.hpp"

namespace urbantoll::gnss {

class EpochOrder {
 public:
  enum class Verdict { Next, Duplicate, OutOfOrder };
  /// Next (and remembered as the last time) when `t` is later than the last admitted time.
  Verdict admit(const GpsTime& t);
  long duplicates() const { return duplicates_; }
  long out_of_order() const { return out_of_order_; }

 private:
  bool have_last_ = false;
  GpsTime last_;
  long duplicates_ = 0;
  long out_of_order_ = 0;
};

}  // namespace urbantoll::gnss
