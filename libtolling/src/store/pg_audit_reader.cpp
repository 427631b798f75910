// The audit's queries on PostgreSQL, the same as on SQLite (sqlite_audit_reader.cpp).
#include "pg_audit_reader.hpp"

#include <mutex>
#include <stdexcept>

#include "audit_common.hpp"
#include "pg_rows.hpp"
#include "tolling/store/store_url.hpp"

namespace urbantoll::store {
namespace {

using charging::ChargeRecord;

class PgAuditReader final : public AuditReader {
 public:
  explicit PgAuditReader(const std::string& url)
      : where_(redact_db_url(url)), conn_(pg_connect(url, "urbantoll-audit")) {
    std::string error;
    PgResult v = pg_exec(conn_.get(), "SELECT max(version) FROM schema_version", where_, error);
    const std::int64_t version = v ? pg_int(v.get(), 0, 0) : 0;
    if (version != kPgSchemaVersion)
      throw std::runtime_error(where_ + ": schema version " +
                               (v ? std::to_string(version) : "absent (" + error + ")") +
                               ", the audit reads version " + std::to_string(kPgSchemaVersion));
  }

  std::vector<ChargeRecord> charges(const ChargeQuery& q) const override {
    std::string sql = std::string("SELECT ") + kChargeColumns + " FROM charges WHERE TRUE";
    PgParams params;
    const auto add = [&](const std::string& column, const std::string& value) {
      params.add(value);
      sql += " AND " + column + " = $" + std::to_string(params.size());
    };
    if (q.vehicle) add("vehicle", *q.vehicle);
    if (q.zone) add("zone", *q.zone);
    if (q.trip) add("trip", *q.trip);
    if (q.day) {
      std::int64_t start = 0, end = 0;
      utc_day_range_ns(*q.day, start, end);
      params.add(start);
      params.add(end);
      sql += " AND start_ns >= $" + std::to_string(params.size() - 1) + " AND start_ns < $" +
             std::to_string(params.size());
    }
    sql += " ORDER BY vehicle, start_ns, zone LIMIT " + std::to_string(q.limit);
    std::lock_guard lock(mutex_);
    PgResult res = run(sql, params);
    std::vector<ChargeRecord> out(static_cast<std::size_t>(PQntuples(res.get())));
    for (int row = 0; row < PQntuples(res.get()); ++row) read_pg_charge(res.get(), row, 0, out[row]);
    return out;
  }

  std::vector<FixRecord> fixes(const std::string& vehicle, std::int64_t start_ns,
                               std::int64_t end_ns) const override {
    PgParams params;
    params.add(vehicle);
    params.add(start_ns);
    params.add(end_ns);
    std::lock_guard lock(mutex_);
    PgResult res =
        run(std::string("SELECT ") + kFixColumns +
                " FROM fixes WHERE vehicle = $1 AND time_ns >= $2 AND time_ns <= $3 ORDER BY time_ns",
            params);
    std::vector<FixRecord> out(static_cast<std::size_t>(PQntuples(res.get())));
    for (int row = 0; row < PQntuples(res.get()); ++row) read_pg_fix(res.get(), row, 0, out[row]);
    return out;
  }

  std::vector<std::string> vehicles() const override {
    std::lock_guard lock(mutex_);
    PgResult res = run("SELECT DISTINCT vehicle FROM charges ORDER BY vehicle", PgParams{});
    std::vector<std::string> out;
    for (int row = 0; row < PQntuples(res.get()); ++row) out.push_back(pg_text(res.get(), row, 0));
    return out;
  }

  ChainVerdict verify_chain(const std::string& vehicle) const override {
    PgParams params;
    params.add(vehicle);
    std::lock_guard lock(mutex_);
    PgResult res =
        run(std::string("SELECT ") + kChargeColumns + " FROM charges WHERE vehicle = $1 ORDER BY chain_index",
            params);
    const auto n = static_cast<std::size_t>(PQntuples(res.get()));
    std::vector<ChargeRecord> records(n);
    std::vector<bool> bad_names(n);
    for (std::size_t i = 0; i < n; ++i)
      bad_names[i] = !read_pg_charge(res.get(), static_cast<int>(i), 0, records[i]);
    return verify_read_chain(vehicle, records, bad_names);
  }

 private:
  PgResult run(const std::string& sql, const PgParams& params) const {
    if (PQstatus(conn_.get()) != CONNECTION_OK) PQreset(conn_.get());  // a reader outlives a server restart
    std::string error;
    PgResult res = pg_exec(conn_.get(), sql, params, where_, error);
    if (!res) throw std::runtime_error(error);
    return res;
  }

  std::string where_;
  PgConn conn_;
  mutable std::mutex mutex_;  // one connection: one query at a time
};

}  // namespace

std::unique_ptr<AuditReader> open_pg_reader(const std::string& url) {
  return std::make_unique<PgAuditReader>(url);
}

}  // namespace urbantoll::store
