// PgFixStore: rows unique within the batch go out as multi-row INSERT ... ON CONFLICT DO NOTHING
// RETURNING the inserted keys; a duplicate's stored row is read back only when a callback wants it.
#include "tolling/store/pg_fix_store.hpp"

#include <map>
#include <string_view>
#include <utility>

#include "batch_writer.hpp"
#include "pg_rows.hpp"
#include "pg_session.hpp"

namespace urbantoll::store {
namespace {

// Rows per INSERT statement: 1000 x 27 parameters stays under libpq's 65535; measured on this
// machine, 200k rows: 250 rows/statement ~ as fast, 1000 slightly faster (docs/store.md).
constexpr int kRowsPerStatement = 1000;

using Key = std::pair<std::string_view, std::int64_t>;

std::string insert_sql(int rows) {
  return std::string("INSERT INTO fixes(") + kFixColumns + ") VALUES " + values_list(rows, kFixColumnCount) +
         " ON CONFLICT (vehicle, time_ns) DO NOTHING RETURNING vehicle, time_ns";
}

}  // namespace

struct PgFixStore::Impl {
  PgSession session;
  StoreSummary summary;
  std::map<int, std::string> insert_sql_by_rows;  // writer-only cache
  BatchWriter<FixRecord> writer;

  Impl(const std::string& url, PgFixStoreOptions options)
      : session(url, "urbantoll-fixes"),
        writer(session.where(), std::move(options),
               [this](auto& batch, bool want, auto& existing, std::string& err) {
                 return write(batch, want, existing, err);
               }) {
    PgResult r = pg_exec_or_throw(
        session.get(), "SELECT count(*), count(DISTINCT vehicle), coalesce(max(time_ns), 0) FROM fixes",
        session.where());
    summary.rows = static_cast<std::uint64_t>(pg_int(r.get(), 0, 0));
    summary.vehicles = static_cast<std::uint64_t>(pg_int(r.get(), 0, 1));
    summary.newest_time_ns = pg_int(r.get(), 0, 2);
    writer.start();
  }

  const std::string& sql_for(int rows) {
    auto it = insert_sql_by_rows.find(rows);
    if (it == insert_sql_by_rows.end()) it = insert_sql_by_rows.emplace(rows, insert_sql(rows)).first;
    return it->second;
  }

  // Inserts batch[firsts[begin..end)]; marks the inserted ones.
  bool insert_chunk(BatchWriter<FixRecord>::Batch& batch, const std::vector<std::size_t>& firsts,
                    std::size_t begin, std::size_t end, std::string& error) {
    PgParams params;
    std::map<Key, std::size_t> index;
    for (std::size_t k = begin; k < end; ++k) {
      const FixRecord& r = batch[firsts[k]].record;
      add_fix_params(params, r);
      index.emplace(Key{r.vehicle, r.time_ns}, firsts[k]);
    }
    PgResult res =
        pg_exec(session.get(), sql_for(static_cast<int>(end - begin)), params, session.where(), error);
    if (!res) return false;
    for (int row = 0; row < PQntuples(res.get()); ++row) {
      const std::string vehicle = pg_text(res.get(), row, 0);
      if (auto it = index.find(Key{vehicle, pg_int(res.get(), row, 1)}); it != index.end())
        batch[it->second].inserted = true;
    }
    return true;
  }

  bool read_stored(const FixRecord& appended, FixRecord& stored, std::string& error) {
    PgParams params;
    params.add(appended.vehicle);
    params.add(appended.time_ns);
    PgResult res =
        pg_exec(session.get(),
                std::string("SELECT ") + kFixColumns + " FROM fixes WHERE vehicle = $1 AND time_ns = $2",
                params, session.where(), error);
    if (!res) return false;
    stored = appended;
    if (PQntuples(res.get()) > 0) read_pg_fix(res.get(), 0, 0, stored);
    stored.epoch_sent_time_s = appended.epoch_sent_time_s;
    return true;
  }

  bool write(BatchWriter<FixRecord>::Batch& batch, bool want_existing, std::vector<FixRecord>& existing,
             std::string& error) {
    // Within the batch the first row of a key wins, as it would row by row.
    std::map<Key, std::size_t> first_of;
    std::vector<std::size_t> firsts, dup_of(batch.size(), batch.size());
    for (std::size_t i = 0; i < batch.size(); ++i) {
      batch[i].inserted = false;
      const auto [it, fresh] = first_of.emplace(Key{batch[i].record.vehicle, batch[i].record.time_ns}, i);
      if (fresh)
        firsts.push_back(i);
      else
        dup_of[i] = it->second;
    }
    std::vector<FixRecord> stored_of(want_existing ? batch.size() : 0);
    const bool ok = session.transaction(
        [&](std::string& err) {
          for (std::size_t b = 0; b < firsts.size(); b += kRowsPerStatement)
            if (!insert_chunk(batch, firsts, b, std::min(firsts.size(), b + kRowsPerStatement), err))
              return false;
          if (!want_existing) return true;
          for (const std::size_t i : firsts)
            if (!batch[i].inserted && !read_stored(batch[i].record, stored_of[i], err)) return false;
          return true;
        },
        error);
    if (!ok || !want_existing) return ok;
    for (std::size_t i = 0; i < batch.size(); ++i) {
      if (batch[i].inserted) continue;
      const std::size_t j = dup_of[i] < batch.size() ? dup_of[i] : i;
      FixRecord e = j != i && batch[j].inserted ? batch[j].record : stored_of[j];
      e.epoch_sent_time_s = batch[i].record.epoch_sent_time_s;
      existing.push_back(std::move(e));
    }
    return true;
  }
};

PgFixStore::PgFixStore(const std::string& url, PgFixStoreOptions options)
    : impl_(std::make_unique<Impl>(url, std::move(options))) {}
PgFixStore::~PgFixStore() { impl_->writer.stop(); }

std::uint64_t PgFixStore::append(FixRecord record) { return impl_->writer.append(std::move(record)); }
std::uint64_t PgFixStore::answered() const { return impl_->writer.answered(); }
bool PgFixStore::flush(std::chrono::milliseconds timeout) { return impl_->writer.flush(timeout); }
std::uint64_t PgFixStore::stored() const { return impl_->writer.stored(); }
std::uint64_t PgFixStore::duplicates() const { return impl_->writer.duplicates(); }
std::uint64_t PgFixStore::failed() const { return impl_->writer.failed(); }
StoreHealth PgFixStore::health() const { return impl_->writer.health(); }
const StoreSummary& PgFixStore::summary_at_open() const { return impl_->summary; }

}  // namespace urbantoll::store
