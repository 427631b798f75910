#include "gnss/solver/epoch_order.hpp"

namespace urbantoll::gnss {

EpochOrder::Verdict EpochOrder::admit(const GpsTime& t) {
  if (have_last_ && !(t > last_)) {
    if (t == last_) {
      ++duplicates_;
      return Verdict::Duplicate;
    }
    ++out_of_order_;
    return Verdict::OutOfOrder;
  }
  have_last_ = true;
  last_ = t;
  return Verdict::Next;
}

}  // namespace urbantoll::gnss
