// libpq plumbing for the PostgreSQL stores and the schema (version 4) they share.
#include "pg_connection.hpp"

#include <array>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "tolling/store/store_url.hpp"

namespace urbantoll::store {
namespace {

// An arbitrary constant naming the urbantoll schema's migration lock (pg_advisory_xact_lock).
constexpr std::int64_t kMigrationLock = 7700120004;

// The same tables as on SQLite (docs/store.md), in PostgreSQL types.
constexpr const char* kCreateV4[] = {
    "CREATE TABLE fixes(vehicle TEXT NOT NULL, time_ns BIGINT NOT NULL, seq BIGINT NOT NULL, week BIGINT, "
    "tow DOUBLE PRECISION, stamp DOUBLE PRECISION, x DOUBLE PRECISION, y DOUBLE PRECISION, z DOUBLE "
    "PRECISION, "
    "lat DOUBLE PRECISION, lon DOUBLE PRECISION, h DOUBLE PRECISION, vel_e DOUBLE PRECISION, "
    "vel_n DOUBLE PRECISION, vel_u DOUBLE PRECISION, status TEXT, mode TEXT, hpl DOUBLE PRECISION, "
    "vpl DOUBLE PRECISION, nsat BIGINT, nsat_in BIGINT, excluded TEXT, road TEXT, segment TEXT, "
    "along_m DOUBLE PRECISION, lateral_m DOUBLE PRECISION, road_margin DOUBLE PRECISION, "
    "PRIMARY KEY(vehicle, time_ns))",
    "CREATE TABLE charges(vehicle TEXT NOT NULL, zone TEXT NOT NULL, trip TEXT NOT NULL, start_ns BIGINT NOT "
    "NULL, "
    "end_ns BIGINT NOT NULL, distance_m DOUBLE PRECISION NOT NULL, amount_minor BIGINT NOT NULL, "
    "currency TEXT NOT NULL, evidence TEXT NOT NULL, status TEXT NOT NULL, band TEXT NOT NULL, "
    "vehicle_class TEXT NOT NULL, detail_json TEXT NOT NULL, chain_index BIGINT NOT NULL, prev_hash TEXT NOT "
    "NULL, "
    "hash TEXT NOT NULL, UNIQUE(vehicle, trip, zone, start_ns, band, evidence), UNIQUE(vehicle, "
    "chain_index))",
    "CREATE INDEX charges_zone_start ON charges(zone, start_ns)",
    "CREATE INDEX charges_start ON charges(start_ns)",
};

}  // namespace

void PgParams::add(double v) {
  std::array<char, 32> buf{};
  std::snprintf(buf.data(), buf.size(), "%.17g", v);
  values_.emplace_back(std::string(buf.data()));
}

std::vector<const char*> PgParams::pointers() const {
  std::vector<const char*> p;
  p.reserve(values_.size());
  for (const auto& v : values_) p.push_back(v ? v->c_str() : nullptr);
  return p;
}

PgConn pg_connect(const std::string& url, const char* application) {
  const char* keys[] = {"dbname", "fallback_application_name", nullptr};
  const char* values[] = {url.c_str(), application, nullptr};
  PgConn c(PQconnectdbParams(keys, values, 1));
  if (!c) throw std::runtime_error(redact_db_url(url) + ": cannot connect: out of memory");
  if (PQstatus(c.get()) == CONNECTION_OK) {
    // NOTICEs ("relation schema_version already exists, skipping") are not errors: not printed.
    PQsetNoticeProcessor(
        c.get(), [](void*, const char*) {}, nullptr);
    return c;
  }
  std::string msg = PQerrorMessage(c.get());  // libpq names host and port, never the password
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  throw std::runtime_error(redact_db_url(url) + ": cannot connect: " + msg);
}

PgResult pg_exec(PGconn* c, const std::string& sql, const PgParams& params, const std::string& where,
                 std::string& error) {
  const std::vector<const char*> p = params.pointers();
  PgResult r(
      PQexecParams(c, sql.c_str(), static_cast<int>(p.size()), nullptr, p.data(), nullptr, nullptr, 0));
  const ExecStatusType st = r ? PQresultStatus(r.get()) : PGRES_FATAL_ERROR;
  if (st == PGRES_COMMAND_OK || st == PGRES_TUPLES_OK) return r;
  error = where + ": " + (r ? PQresultErrorMessage(r.get()) : PQerrorMessage(c));
  while (!error.empty() && (error.back() == '\n' || error.back() == ' ')) error.pop_back();
  if (PQstatus(c) != CONNECTION_OK) error += " (connection lost)";
  return nullptr;
}

PgResult pg_exec(PGconn* c, const std::string& sql, const std::string& where, std::string& error) {
  return pg_exec(c, sql, PgParams{}, where, error);
}

PgResult pg_exec_or_throw(PGconn* c, const std::string& sql, const std::string& where) {
  std::string error;
  PgResult r = pg_exec(c, sql, where, error);
  if (!r) throw std::runtime_error(error + " (in: " + sql.substr(0, 80) + ")");
  return r;
}

void migrate_pg_schema(PGconn* c, const std::string& where) {
  pg_exec_or_throw(c, "BEGIN", where);
  try {
    pg_exec_or_throw(c, "SELECT pg_advisory_xact_lock(" + std::to_string(kMigrationLock) + ")", where);
    pg_exec_or_throw(c, "CREATE TABLE IF NOT EXISTS schema_version(version INTEGER NOT NULL)", where);
    PgResult v = pg_exec_or_throw(c, "SELECT coalesce(max(version), 0) FROM schema_version", where);
    const std::int64_t version = pg_int(v.get(), 0, 0);
    if (version > kPgSchemaVersion)
      throw std::runtime_error(where + ": schema version " + std::to_string(version) +
                               " is newer than this program's (" + std::to_string(kPgSchemaVersion) +
                               "); refusing to use it");
    if (version != 0 && version < kPgSchemaVersion)  // no PostgreSQL store before version 4
      throw std::runtime_error(where + ": unknown schema version " + std::to_string(version));
    if (version == 0) {
      for (const char* sql : kCreateV4) pg_exec_or_throw(c, sql, where);
      pg_exec_or_throw(
          c, "INSERT INTO schema_version(version) VALUES(" + std::to_string(kPgSchemaVersion) + ")", where);
    }
    pg_exec_or_throw(c, "COMMIT", where);
  } catch (...) {
    PgResult(PQexec(c, "ROLLBACK"));
    throw;
  }
}

std::string pg_text(const PGresult* r, int row, int col) {
  if (PQgetisnull(r, row, col)) return {};
  return std::string(PQgetvalue(r, row, col), static_cast<std::size_t>(PQgetlength(r, row, col)));
}

std::int64_t pg_int(const PGresult* r, int row, int col) {
  return std::strtoll(PQgetvalue(r, row, col), nullptr, 10);
}

double pg_double(const PGresult* r, int row, int col) {
  return std::strtod(PQgetvalue(r, row, col), nullptr);
}

}  // namespace urbantoll::store
