// ChargeStore on PostgreSQL (libpq): per batch, one query finds the stored duplicates, the new
// records are chained and written by multi-row INSERTs in one transaction.
#pragma once

#include <memory>
#include <string>

#include "tolling/store/charge_store.hpp"
#include "tolling/store/sqlite_charge_store.hpp"

namespace urbantoll::store {

class PgChargeStore final : public ChargeStore {
 public:
  /// As PgFixStore: connects, creates or migrates; throws naming the URL without its password.
  explicit PgChargeStore(const std::string& url, ChargeStoreOptions options = {});
  ~PgChargeStore() override;
  PgChargeStore(const PgChargeStore&) = delete;
  PgChargeStore& operator=(const PgChargeStore&) = delete;

  void append(charging::ChargeRecord record) override;
  bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) override;
  std::uint64_t stored() const override;
  std::uint64_t duplicates() const override;
  StoreHealth health() const override;
  std::uint64_t failed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::store
