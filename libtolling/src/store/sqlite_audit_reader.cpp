// The audit's queries on SQLite: charges by filters, a vehicle's fixes in a time range, the
// vehicles, and the verification of a vehicle's chain.
#include "sqlite_audit_reader.hpp"

#include <sqlite3.h>

#include <mutex>
#include <stdexcept>

#include "audit_common.hpp"
#include "sqlite_rows.hpp"
#include "sqlite_schema.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;

class SqliteAuditReader final : public AuditReader {
 public:
  explicit SqliteAuditReader(const std::string& path) : path_(path), db_(open_sqlite_checked(path, true)) {
    const std::int64_t version = sqlite_query_int(db_.get(), path_, "PRAGMA user_version");
    if (version != kSqliteSchemaVersion)
      throw std::runtime_error(path_ + ": schema version " + std::to_string(version) +
                               ", the audit reads version " + std::to_string(kSqliteSchemaVersion) +
                               " (open it once with a writer to migrate)");
  }

  std::vector<ChargeRecord> charges(const ChargeQuery& q) const override {
    std::string sql = std::string("SELECT ") + kChargeColumns + " FROM charges WHERE 1";
    std::vector<std::string> texts;
    std::int64_t day_start = 0, day_end = 0;
    if (q.vehicle) sql += " AND vehicle = ?" + add(texts, *q.vehicle);
    if (q.zone) sql += " AND zone = ?" + add(texts, *q.zone);
    if (q.trip) sql += " AND trip = ?" + add(texts, *q.trip);
    if (q.day) {
      utc_day_range_ns(*q.day, day_start, day_end);
      sql += " AND start_ns >= ?" + std::to_string(texts.size() + 1) + " AND start_ns < ?" +
             std::to_string(texts.size() + 2);
    }
    sql += " ORDER BY vehicle, start_ns, zone LIMIT " + std::to_string(q.limit);
    std::lock_guard lock(mutex_);
    SqliteStmt st = sqlite_prepare(db_.get(), path_, sql.c_str());
    int col = 1;
    for (const std::string& t : texts)
      sqlite3_bind_text(st.get(), col++, t.data(), static_cast<int>(t.size()), SQLITE_STATIC);
    if (q.day) {
      sqlite3_bind_int64(st.get(), col++, day_start);
      sqlite3_bind_int64(st.get(), col, day_end);
    }
    std::vector<ChargeRecord> out;
    each_row(st.get(), [&] { read_charge(st.get(), 0, out.emplace_back()); });
    return out;
  }

  std::vector<FixRecord> fixes(const std::string& vehicle, std::int64_t start_ns,
                               std::int64_t end_ns) const override {
    const std::string sql =
        std::string("SELECT ") + kFixColumns +
        " FROM fixes WHERE vehicle = ?1 AND time_ns >= ?2 AND time_ns <= ?3 ORDER BY time_ns";
    std::lock_guard lock(mutex_);
    SqliteStmt st = sqlite_prepare(db_.get(), path_, sql.c_str());
    sqlite3_bind_text(st.get(), 1, vehicle.data(), static_cast<int>(vehicle.size()), SQLITE_STATIC);
    sqlite3_bind_int64(st.get(), 2, start_ns);
    sqlite3_bind_int64(st.get(), 3, end_ns);
    std::vector<FixRecord> out;
    each_row(st.get(), [&] { read_fix(st.get(), 0, out.emplace_back()); });
    return out;
  }

  std::vector<std::string> vehicles() const override {
    std::lock_guard lock(mutex_);
    SqliteStmt st = sqlite_prepare(db_.get(), path_, "SELECT DISTINCT vehicle FROM charges ORDER BY vehicle");
    std::vector<std::string> out;
    each_row(st.get(), [&] { out.push_back(sqlite_column_text(st.get(), 0)); });
    return out;
  }

  ChainVerdict verify_chain(const std::string& vehicle) const override {
    const std::string sql =
        std::string("SELECT ") + kChargeColumns + " FROM charges WHERE vehicle = ?1 ORDER BY chain_index";
    std::lock_guard lock(mutex_);
    SqliteStmt st = sqlite_prepare(db_.get(), path_, sql.c_str());
    sqlite3_bind_text(st.get(), 1, vehicle.data(), static_cast<int>(vehicle.size()), SQLITE_STATIC);
    std::vector<ChargeRecord> records;
    std::vector<bool> bad_names;
    each_row(st.get(), [&] { bad_names.push_back(!read_charge(st.get(), 0, records.emplace_back())); });
    return verify_read_chain(vehicle, records, bad_names);
  }

 private:
  static std::string add(std::vector<std::string>& texts, const std::string& value) {
    texts.push_back(value);
    return std::to_string(texts.size());
  }

  template <class OnRow>
  void each_row(sqlite3_stmt* st, OnRow&& on_row) const {
    int rc = SQLITE_ROW;
    while ((rc = sqlite3_step(st)) == SQLITE_ROW) on_row();
    if (rc != SQLITE_DONE)
      throw std::runtime_error(path_ + ": " + sqlite3_errmsg(db_.get()) + " (" + sqlite_code_name(rc) + ")");
  }

  std::string path_;
  SqliteDb db_;
  mutable std::mutex mutex_;  // one connection, NOMUTEX: one query at a time
};

}  // namespace

std::unique_ptr<AuditReader> open_sqlite_reader(const std::string& path) {
  return std::make_unique<SqliteAuditReader>(path);
}

}  // namespace urbantoll::store
