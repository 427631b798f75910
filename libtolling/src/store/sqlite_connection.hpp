// An SQLite connection as the stores open it: checked (quick_check), WAL, synchronous=NORMAL, a
// busy timeout; and the small helpers that throw errors naming the database.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace urbantoll::store {

struct SqliteCloser {
  void operator()(sqlite3* db) const;
};
struct SqliteFinalizer {
  void operator()(sqlite3_stmt* s) const;
};
using SqliteDb = std::unique_ptr<sqlite3, SqliteCloser>;
using SqliteStmt = std::unique_ptr<sqlite3_stmt, SqliteFinalizer>;

/// Opens `path` (created unless read_only), refuses a file that is not a database or is corrupt
/// (`PRAGMA quick_check`, the first problem named), sets WAL and synchronous=NORMAL (writers);
/// throws std::runtime_error naming the file.
SqliteDb open_sqlite_checked(const std::string& path, bool read_only);

/// "SQLITE_BUSY" etc. for a (possibly extended) result code.
const char* sqlite_code_name(int rc);
/// Runs SQL without rows; throws std::runtime_error naming `path`, the SQL and the error.
void sqlite_exec(sqlite3* db, const std::string& path, const char* sql);
/// The first column of the first row of `sql`; throws like sqlite_exec.
std::int64_t sqlite_query_int(sqlite3* db, const std::string& path, const char* sql);
/// A prepared statement; throws like sqlite_exec.
SqliteStmt sqlite_prepare(sqlite3* db, const std::string& path, const char* sql);
/// Column text ("" for NULL).
std::string sqlite_column_text(sqlite3_stmt* st, int col);

}  // namespace urbantoll::store
