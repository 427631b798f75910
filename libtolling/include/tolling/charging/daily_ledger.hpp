// A vehicle's money per zone and local day across its trips: what was billed (for the daily cap)
// and whether the entry fee was paid (once per day), forgotten once the days are past.
#pragma once

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <utility>

namespace urbantoll::charging {

class DailyLedger {
 public:
  using Key = std::pair<std::uint32_t, std::string>;  // zone index, local day "YYYY-MM-DD"

  std::int64_t billed_minor(const Key& k) const {
    const auto it = billed_.find(k);
    return it == billed_.end() ? 0 : it->second;
  }
  void bill(const Key& k, std::int64_t minor) { billed_[k] += minor; }
  bool entry_paid(const Key& k) const { return entry_paid_.count(k) != 0; }
  void pay_entry(const Key& k) { entry_paid_.insert(k); }
  /// Drops the days before `day` (fixes come in time order: those days will not be charged again).
  void forget_before(const std::string& day) {
    std::erase_if(billed_, [&](const auto& kv) { return kv.first.second < day; });
    std::erase_if(entry_paid_, [&](const Key& k) { return k.second < day; });
  }
  std::size_t size() const { return billed_.size() + entry_paid_.size(); }

 private:
  std::map<Key, std::int64_t> billed_;
  std::set<Key> entry_paid_;
};

}  // namespace urbantoll::charging
