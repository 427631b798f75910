// Opening a store by what `--db` names: a file path (SQLite, the embedded default) or a
// postgresql:// URL (libpq). One schema and one migration sequence on both engines.
#pragma once

#include <memory>
#include <string>

#include "tolling/store/audit_reader.hpp"
#include "tolling/store/charge_store.hpp"
#include "tolling/store/fix_store.hpp"

namespace urbantoll::store {

enum class Engine { Sqlite, Postgres };
/// Postgres for "postgresql://..." or "postgres://...", else Sqlite (a path).
Engine engine_of(const std::string& db);

/// The writers of one database: fixes and charges. Throws std::runtime_error naming the database
/// (never the password of a URL) when it cannot be opened, checked or migrated.
struct StoreWriters {
  std::unique_ptr<FixStore> fixes;
  std::unique_ptr<ChargeStore> charges;
};
StoreWriters open_writers(const std::string& db);
/// A read-only view for the audit.
std::unique_ptr<AuditReader> open_reader(const std::string& db);

/// `db` safe to log: the password of a URL (postgresql://user:secret@host/db), of a `password=`
/// query parameter or of a keyword/value string ("host=h password=secret") replaced by "***".
std::string redact_db_url(const std::string& db);

}  // namespace urbantoll::store
