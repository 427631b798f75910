// ChargeStore on SQLite: the charges table of schema version 4 beside the fixes, written by a
// batching writer thread (group commit, retry, back-pressure), each vehicle's records chained.
#pragma once

#include <memory>
#include <string>

#include "tolling/store/charge_store.hpp"
#include "tolling/store/writer_options.hpp"

namespace urbantoll::store {

using ChargeStoreOptions = WriterOptions<charging::ChargeRecord>;

class SqliteChargeStore final : public ChargeStore {
 public:
  /// Opens (creates) the database, checks it and creates or migrates the schema to version 4
  /// (as SqliteFixStore does); throws std::runtime_error naming the file, std::invalid_argument on
  /// invalid options.
  explicit SqliteChargeStore(const std::string& path, ChargeStoreOptions options = {});
  ~SqliteChargeStore() override;  // flushes (bounded by give_up_after), stops the writer
  SqliteChargeStore(const SqliteChargeStore&) = delete;
  SqliteChargeStore& operator=(const SqliteChargeStore&) = delete;

  void append(charging::ChargeRecord record) override;
  bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) override;
  std::uint64_t stored() const override;
  std::uint64_t duplicates() const override;
  StoreHealth health() const override;
  /// Records given up at shutdown.
  std::uint64_t failed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::store
