// `--db` to a store: a postgresql:// URL opens the libpq engines, anything else is an SQLite file.
#include "tolling/store/store_url.hpp"

#include <regex>

#include "pg_audit_reader.hpp"
#include "sqlite_audit_reader.hpp"
#include "tolling/store/pg_charge_store.hpp"
#include "tolling/store/pg_fix_store.hpp"
#include "tolling/store/sqlite_charge_store.hpp"
#include "tolling/store/sqlite_fix_store.hpp"

namespace urbantoll::store {

Engine engine_of(const std::string& db) {
  const bool pg = db.rfind("postgresql://", 0) == 0 || db.rfind("postgres://", 0) == 0;
  return pg ? Engine::Postgres : Engine::Sqlite;
}

StoreWriters open_writers(const std::string& db) {
  StoreWriters w;
  if (engine_of(db) == Engine::Postgres) {
    w.fixes = std::make_unique<PgFixStore>(db);
    w.charges = std::make_unique<PgChargeStore>(db);
  } else {
    w.fixes = std::make_unique<SqliteFixStore>(db);
    w.charges = std::make_unique<SqliteChargeStore>(db);
  }
  return w;
}

std::unique_ptr<AuditReader> open_reader(const std::string& db) {
  return engine_of(db) == Engine::Postgres ? open_pg_reader(db) : open_sqlite_reader(db);
}

std::string redact_db_url(const std::string& db) {
  // scheme://user:password@host: the userinfo's password (up to the last '@' before the path).
  static const std::regex kUserinfo(R"(^([a-zA-Z][a-zA-Z0-9+.-]*://[^:/@?#]*):[^/?#]*@)");
  // password=... as a URL query parameter or a keyword/value pair (quoted or not).
  static const std::regex kParam(R"((^|[?&\s])password\s*=\s*('([^'\\]|\\.)*'|[^&\s]*))", std::regex::icase);
  std::string out = std::regex_replace(db, kUserinfo, "$1:***@");
  return std::regex_replace(out, kParam, "$1password=***");
}

}  // namespace urbantoll::store
