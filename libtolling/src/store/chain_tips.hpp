// The last (chain_index, hash) of each vehicle's chain as the writer knows it: loaded lazily from
// the database at a vehicle's first record, advanced tentatively during a transaction, kept only
// once it commits.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "tolling/charging/charge_record.hpp"
#include "tolling/store/hash_chain.hpp"

namespace urbantoll::store {

struct ChainTip {
  std::uint64_t index = 0;  // 0: no record yet
  std::string hash = genesis_hash();
};

class ChainTips {
 public:
  /// The vehicle's tip for the current transaction; `load(vehicle, tip)` reads the stored one
  /// (returns false on a database error, which fails the attempt).
  template <class Load>
  bool tip(const std::string& vehicle, Load&& load, ChainTip*& out) {
    if (auto t = tentative_.find(vehicle); t != tentative_.end()) {
      out = &t->second;
      return true;
    }
    ChainTip tip;
    if (auto c = committed_.find(vehicle); c != committed_.end())
      tip = c->second;
    else if (!load(vehicle, tip))
      return false;
    out = &tentative_.emplace(vehicle, std::move(tip)).first->second;
    return true;
  }
  /// Gives the record the next place in the chain of `tip` and advances it.
  static void link(charging::ChargeRecord& r, ChainTip& tip) {
    r.chain_index = tip.index + 1;
    r.prev_hash = tip.hash;
    r.hash = chain_hash(r.prev_hash, r);
    tip.index = r.chain_index;
    tip.hash = r.hash;
  }
  /// The transaction committed: its tips become the known ones.
  void commit() {
    for (auto& [vehicle, tip] : tentative_) committed_[vehicle] = std::move(tip);
    tentative_.clear();
  }
  /// The transaction failed: forget everything (another writer may have extended a chain; the
  /// next attempt reloads from the database).
  void discard() {
    tentative_.clear();
    committed_.clear();
  }

 private:
  std::unordered_map<std::string, ChainTip> committed_, tentative_;
};

}  // namespace urbantoll::store
