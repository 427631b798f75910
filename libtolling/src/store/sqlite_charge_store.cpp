// SqliteChargeStore: per record, the stored row of its key (a duplicate) or its place in the
// vehicle's chain, then the INSERT; one transaction per batch, retried whole on failure.
#include "tolling/store/sqlite_charge_store.hpp"

#include <sqlite3.h>

#include "batch_writer.hpp"
#include "chain_tips.hpp"
#include "sqlite_rows.hpp"
#include "sqlite_schema.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;

const std::string kInsert = std::string("INSERT INTO charges(") + kChargeColumns +
                            ") VALUES(?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12, ?13, ?14, ?15, ?16)";
const std::string kSelectKey =
    std::string("SELECT ") + kChargeColumns +
    " FROM charges WHERE vehicle = ?1 AND trip = ?2 AND zone = ?3 AND start_ns = ?4 "
    "AND band = ?5 AND evidence = ?6";
constexpr const char* kSelectTip =
    "SELECT chain_index, hash FROM charges WHERE vehicle = ?1 ORDER BY chain_index DESC LIMIT 1";

void bind_text(sqlite3_stmt* st, int col, const std::string& s) {
  sqlite3_bind_text(st, col, s.data(), static_cast<int>(s.size()), SQLITE_STATIC);
}

}  // namespace

struct SqliteChargeStore::Impl {
  std::string path;
  SqliteDb db;
  SqliteStmt insert, select_key, select_tip, begin, commit, rollback;
  ChainTips tips;
  std::string error;  // of the failed step of the current attempt
  BatchWriter<ChargeRecord> writer;

  Impl(const std::string& p, ChargeStoreOptions options)
      : path(p),
        writer(p, std::move(options), [this](auto& batch, bool want, auto& existing, std::string& err) {
          return write(batch, want, existing, err);
        }) {
    db = open_sqlite_checked(path, false);
    migrate_sqlite_schema(db.get(), path);
    insert = sqlite_prepare(db.get(), path, kInsert.c_str());
    select_key = sqlite_prepare(db.get(), path, kSelectKey.c_str());
    select_tip = sqlite_prepare(db.get(), path, kSelectTip);
    begin = sqlite_prepare(db.get(), path, "BEGIN IMMEDIATE");
    commit = sqlite_prepare(db.get(), path, "COMMIT");
    rollback = sqlite_prepare(db.get(), path, "ROLLBACK");
    writer.start();
  }

  // Steps a statement to its end (or its first row when `row` is given); false on an error.
  bool step(sqlite3_stmt* st, bool* row = nullptr) {
    const int rc = sqlite3_step(st);
    if (row) *row = rc == SQLITE_ROW;
    const bool ok = rc == SQLITE_ROW || rc == SQLITE_DONE;
    if (!ok) error = path + ": " + sqlite3_errmsg(db.get()) + " (" + sqlite_code_name(rc) + ")";
    return ok;
  }

  bool load_tip(const std::string& vehicle, ChainTip& tip) {
    sqlite3_stmt* st = select_tip.get();
    bind_text(st, 1, vehicle);
    bool row = false;
    const bool ok = step(st, &row);
    if (ok && row) {
      tip.index = static_cast<std::uint64_t>(sqlite3_column_int64(st, 0));
      tip.hash = sqlite_column_text(st, 1);
    }
    sqlite3_reset(st);
    return ok;
  }

  // A stored record with the same key: a duplicate (its stored row kept for the callback).
  bool find_stored(const ChargeRecord& r, bool& found, ChargeRecord& stored) {
    sqlite3_stmt* st = select_key.get();
    bind_text(st, 1, r.vehicle);
    bind_text(st, 2, r.trip);
    bind_text(st, 3, r.zone);
    sqlite3_bind_int64(st, 4, r.start_ns);
    bind_text(st, 5, r.band);
    sqlite3_bind_text(st, 6, charging::to_string(r.evidence), -1, SQLITE_STATIC);
    const bool ok = step(st, &found);
    if (ok && found) read_charge(st, 0, stored);
    sqlite3_reset(st);
    return ok;
  }

  bool write_row(PendingRow<ChargeRecord>& p, bool want_existing, std::vector<ChargeRecord>& existing) {
    bool found = false;
    ChargeRecord stored;
    if (!find_stored(p.record, found, stored)) return false;
    p.inserted = !found;
    if (found) {
      if (want_existing) existing.push_back(std::move(stored));
      return true;
    }
    ChainTip* tip = nullptr;
    if (!tips.tip(
            p.record.vehicle, [this](const std::string& v, ChainTip& t) { return load_tip(v, t); }, tip))
      return false;
    ChainTips::link(p.record, *tip);
    bind_charge(insert.get(), 1, p.record);
    const bool ok = step(insert.get());
    sqlite3_reset(insert.get());
    return ok;
  }

  bool write(BatchWriter<ChargeRecord>::Batch& batch, bool want_existing, std::vector<ChargeRecord>& existing,
             std::string& err) {
    bool ok = step(begin.get());
    sqlite3_reset(begin.get());
    for (std::size_t i = 0; ok && i < batch.size(); ++i) ok = write_row(batch[i], want_existing, existing);
    sqlite3_clear_bindings(insert.get());  // the bound strings live in the batch
    sqlite3_clear_bindings(select_key.get());
    sqlite3_clear_bindings(select_tip.get());
    if (ok) {
      ok = step(commit.get());
      sqlite3_reset(commit.get());
    }
    if (ok) {
      tips.commit();
      return true;
    }
    err = error;
    if (!sqlite3_get_autocommit(db.get())) {
      sqlite3_step(rollback.get());
      sqlite3_reset(rollback.get());
    }
    tips.discard();
    existing.clear();
    return false;
  }
};

SqliteChargeStore::SqliteChargeStore(const std::string& path, ChargeStoreOptions options)
    : impl_(std::make_unique<Impl>(path, std::move(options))) {}

SqliteChargeStore::~SqliteChargeStore() { impl_->writer.stop(); }

void SqliteChargeStore::append(charging::ChargeRecord record) { impl_->writer.append(std::move(record)); }
bool SqliteChargeStore::flush(std::chrono::milliseconds timeout) { return impl_->writer.flush(timeout); }
std::uint64_t SqliteChargeStore::stored() const { return impl_->writer.stored(); }
std::uint64_t SqliteChargeStore::duplicates() const { return impl_->writer.duplicates(); }
std::uint64_t SqliteChargeStore::failed() const { return impl_->writer.failed(); }
StoreHealth SqliteChargeStore::health() const { return impl_->writer.health(); }

}  // namespace urbantoll::store
