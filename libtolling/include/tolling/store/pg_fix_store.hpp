// FixStore on PostgreSQL (libpq): the fixes table of schema version 4, batches written by a writer
// thread as multi-row INSERT ... ON CONFLICT DO NOTHING RETURNING; a lost connection reconnects.
#pragma once

#include <memory>
#include <string>

#include "tolling/store/fix_store.hpp"
#include "tolling/store/writer_options.hpp"

namespace urbantoll::store {

using PgFixStoreOptions = WriterOptions<FixRecord>;

/// How a batch reaches the table (docs/store.md has the measured rates of both):
///  - Copy: COPY into a temporary table, then INSERT ... SELECT ... ON CONFLICT DO NOTHING
///    RETURNING (the default: the faster one);
///  - Values: multi-row INSERT ... VALUES ... ON CONFLICT DO NOTHING RETURNING, 1000 rows each.
enum class PgWriteMethod { Copy, Values };

class PgFixStore final : public FixStore {
 public:
  /// Connects to `url` (postgresql://user@host:port/db?..., as PQconnectdb takes it), creates or
  /// migrates the schema; throws std::runtime_error naming the URL without its password.
  explicit PgFixStore(const std::string& url, PgFixStoreOptions options = {},
                      PgWriteMethod method = PgWriteMethod::Copy);
  ~PgFixStore() override;  // flushes (bounded by give_up_after), stops the writer
  PgFixStore(const PgFixStore&) = delete;
  PgFixStore& operator=(const PgFixStore&) = delete;

  std::uint64_t append(FixRecord record) override;
  std::uint64_t answered() const override;
  bool flush(std::chrono::milliseconds timeout = std::chrono::hours(24)) override;
  std::uint64_t stored() const override;
  std::uint64_t duplicates() const override;
  std::uint64_t failed() const override;
  StoreHealth health() const override;
  const StoreSummary& summary_at_open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace urbantoll::store
