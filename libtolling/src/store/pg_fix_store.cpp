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

// COPY text format: tab-separated, \\N for NULL, backslash escapes in text.
void copy_text(std::string& out, const std::string& s) {
  for (const char c : s) {
    switch (c) {
      case '\\':
        out += "\\\\";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        out += c;
    }
  }
}

void copy_row(std::string& out, const FixRecord& r) {
  PgParams p;
  add_fix_params(p, r);
  const std::vector<const char*> values = p.pointers();
  for (std::size_t c = 0; c < values.size(); ++c) {
    if (c) out += '\t';
    if (values[c])
      copy_text(out, values[c]);
    else
      out += "\\N";
  }
  out += '\n';
}

}  // namespace

struct PgFixStore::Impl {
  PgWriteMethod method;
  PgSession session;
  StoreSummary summary;
  std::map<int, std::string> insert_sql_by_rows;  // writer-only cache
  BatchWriter<FixRecord> writer;

  Impl(const std::string& url, PgFixStoreOptions options, PgWriteMethod m)
      : method(m),
        session(url, "urbantoll-fixes"),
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

  // COPY of batch[firsts] into a temporary table, then one INSERT ... SELECT for all of them.
  bool copy_rows(BatchWriter<FixRecord>::Batch& batch, const std::vector<std::size_t>& firsts,
                 std::string& error) {
    PGconn* c = session.get();
    if (!pg_exec(
            c,
            "CREATE TEMP TABLE IF NOT EXISTS fixes_in (LIKE fixes INCLUDING DEFAULTS) ON COMMIT DELETE ROWS",
            session.where(), error))
      return false;
    PgResult copy(PQexec(c, (std::string("COPY fixes_in(") + kFixColumns + ") FROM STDIN").c_str()));
    if (PQresultStatus(copy.get()) != PGRES_COPY_IN) {
      error = session.where() + ": COPY: " + (copy ? PQresultErrorMessage(copy.get()) : PQerrorMessage(c));
      return false;
    }
    std::string data;
    std::map<Key, std::size_t> index;
    for (const std::size_t i : firsts) {
      copy_row(data, batch[i].record);
      index.emplace(Key{batch[i].record.vehicle, batch[i].record.time_ns}, i);
    }
    if (PQputCopyData(c, data.data(), static_cast<int>(data.size())) != 1 || PQputCopyEnd(c, nullptr) != 1) {
      error = session.where() + ": COPY: " + PQerrorMessage(c);
      return false;
    }
    for (PgResult r(PQgetResult(c)); r; r.reset(PQgetResult(c))) {
      if (PQresultStatus(r.get()) != PGRES_COMMAND_OK) {
        error = session.where() + ": COPY: " + PQresultErrorMessage(r.get());
        while (PgResult(PQgetResult(c))) {
        }
        return false;
      }
    }
    PgResult res =
        pg_exec(c,
                std::string("INSERT INTO fixes(") + kFixColumns + ") SELECT " + kFixColumns +
                    " FROM fixes_in ON CONFLICT (vehicle, time_ns) DO NOTHING RETURNING vehicle, time_ns",
                session.where(), error);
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
          if (method == PgWriteMethod::Copy && !firsts.empty() && !copy_rows(batch, firsts, err))
            return false;
          for (std::size_t b = 0; method == PgWriteMethod::Values && b < firsts.size();
               b += kRowsPerStatement)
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

PgFixStore::PgFixStore(const std::string& url, PgFixStoreOptions options, PgWriteMethod method)
    : impl_(std::make_unique<Impl>(url, std::move(options), method)) {}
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
