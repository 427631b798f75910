// The SQLite schema (PRAGMA user_version 4: fixes and charges) and its migrations from versions
// 0/1, 2 and 3; shared by the fix store, the charge store and the audit reader.
#pragma once

#include <string>

#include "sqlite_connection.hpp"

namespace urbantoll::store {

inline constexpr int kSqliteSchemaVersion = 4;

/// Creates or migrates the schema in one IMMEDIATE transaction (two stores opening the same file
/// migrate once); throws std::runtime_error naming `path` on an unknown layout or a newer version.
void migrate_sqlite_schema(sqlite3* db, const std::string& path);

}  // namespace urbantoll::store
