// An AuditReader over vectors in memory, for the audit's tests without a database: the queries
// filter and order as the contract says; a chain is intact unless a test marks one of its records.
#pragma once

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "common/charges_csv.hpp"
#include "tolling/store/audit_reader.hpp"

namespace urbantoll::test {

class MemoryAuditReader final : public store::AuditReader {
 public:
  void add(charging::ChargeRecord record) {
    std::uint64_t index = 1;
    for (const auto& r : charges_) index += r.vehicle == record.vehicle ? 1 : 0;
    record.chain_index = index;
    charges_.push_back(std::move(record));
  }
  void add(store::FixRecord fix) { fixes_.push_back(std::move(fix)); }
  /// The vehicle's chain fails at `chain_index` for `reason` (as a store's verification would).
  void break_chain(const std::string& vehicle, std::uint64_t chain_index, std::string reason) {
    broken_[vehicle] = {chain_index, std::move(reason)};
  }
  /// How many times charges() was asked, and the last query (to check the limits passed down).
  std::size_t charge_queries() const { return queries_; }
  const store::ChargeQuery& last_query() const { return last_; }

  std::vector<charging::ChargeRecord> charges(const store::ChargeQuery& q) const override {
    ++queries_;
    last_ = q;
    std::vector<charging::ChargeRecord> out;
    for (const auto& r : charges_)
      if ((!q.vehicle || *q.vehicle == r.vehicle) && (!q.zone || *q.zone == r.zone) &&
          (!q.trip || *q.trip == r.trip) && (!q.day || *q.day == service::utc_day(r.start_ns)))
        out.push_back(r);
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
      return std::tie(a.vehicle, a.start_ns, a.zone) < std::tie(b.vehicle, b.start_ns, b.zone);
    });
    if (out.size() > q.limit) out.resize(q.limit);
    return out;
  }

  std::vector<store::FixRecord> fixes(const std::string& vehicle, std::int64_t start_ns,
                                      std::int64_t end_ns) const override {
    std::vector<store::FixRecord> out;
    for (const auto& f : fixes_)
      if (f.vehicle == vehicle && f.time_ns >= start_ns && f.time_ns <= end_ns) out.push_back(f);
    std::stable_sort(out.begin(), out.end(),
                     [](const auto& a, const auto& b) { return a.time_ns < b.time_ns; });
    return out;
  }

  std::vector<std::string> vehicles() const override {
    std::set<std::string> v;
    for (const auto& r : charges_) v.insert(r.vehicle);
    return {v.begin(), v.end()};
  }

  store::ChainVerdict verify_chain(const std::string& vehicle) const override {
    store::ChainVerdict v;
    v.vehicle = vehicle;
    for (const auto& r : charges_) v.records += r.vehicle == vehicle ? 1 : 0;
    if (const auto it = broken_.find(vehicle); it != broken_.end()) {
      v.intact = false;
      v.first_bad_index = it->second.first;
      v.reason = it->second.second;
    }
    return v;
  }

 private:
  std::vector<charging::ChargeRecord> charges_;
  std::vector<store::FixRecord> fixes_;
  std::map<std::string, std::pair<std::uint64_t, std::string>> broken_;
  mutable std::size_t queries_ = 0;
  mutable store::ChargeQuery last_;
};

}  // namespace urbantoll::test
