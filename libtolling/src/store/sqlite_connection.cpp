// Opening and checking an SQLite database for the stores; small helpers throwing located errors.
#include "sqlite_connection.hpp"

#include <sqlite3.h>

#include <algorithm>
#include <stdexcept>

namespace urbantoll::store {
namespace {

// Another process (an operator's sqlite3 shell, a backup) may hold the write lock for a moment;
// longer than this, the attempt fails and is retried with back-off, so a writer never sits
// inside SQLite for long.
constexpr int kBusyTimeoutMs = 2000;

// quick_check reports "*** in database main ***" then one problem a line: keep the first problem.
std::string first_problem(const std::string& report) {
  std::size_t begin = 0;
  while (begin < report.size()) {
    const std::size_t end = std::min(report.find('\n', begin), report.size());
    if (report.compare(begin, 3, "***") != 0) return report.substr(begin, end - begin);
    begin = end + 1;
  }
  return report;
}

void check_integrity(sqlite3* db, const std::string& path) {
  sqlite3_stmt* raw = nullptr;
  int check = sqlite3_prepare_v2(db, "PRAGMA quick_check", -1, &raw, nullptr);
  SqliteStmt st(raw);
  std::string first = sqlite3_errmsg(db);
  if (check == SQLITE_OK) {
    check = sqlite3_step(st.get());
    first = check == SQLITE_ROW ? first_problem(sqlite_column_text(st.get(), 0)) : sqlite3_errmsg(db);
  }
  if ((check & 0xff) == SQLITE_NOTADB) throw std::runtime_error(path + ": not an SQLite database");
  if (check != SQLITE_ROW && (check & 0xff) != SQLITE_CORRUPT)
    throw std::runtime_error(path + ": cannot check the database: " + first + " (" + sqlite_code_name(check) +
                             ")");
  if (check != SQLITE_ROW || first != "ok")
    throw std::runtime_error(path + ": database is corrupt (quick_check: " + first + "); refusing to use it");
}

}  // namespace

void SqliteCloser::operator()(sqlite3* db) const { sqlite3_close(db); }
void SqliteFinalizer::operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }

SqliteDb open_sqlite_checked(const std::string& path, bool read_only) {
  sqlite3* raw = nullptr;
  // NOMUTEX: a connection is used by one thread at a time (the opener, then the writer).
  const int flags =
      (read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE) | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  SqliteDb db(raw);  // closed even when open failed
  if (rc != SQLITE_OK) throw std::runtime_error(path + ": cannot open: " + sqlite3_errmsg(raw));
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, kBusyTimeoutMs);
  check_integrity(raw, path);
  if (read_only) return db;
  // synchronous=NORMAL in WAL mode: a commit survives a crash of the process (kill -9); a power
  // loss or an OS crash may lose the last transactions (never corrupts the file).
  sqlite_exec(raw, path, "PRAGMA journal_mode=WAL");
  sqlite_exec(raw, path, "PRAGMA synchronous=NORMAL");
  return db;
}

SqliteStmt sqlite_prepare(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* st = nullptr;
  if (sqlite3_prepare_v3(db, sql, -1, SQLITE_PREPARE_PERSISTENT, &st, nullptr) != SQLITE_OK)
    throw std::runtime_error(path + ": cannot prepare " + sql + ": " + sqlite3_errmsg(db));
  return SqliteStmt(st);
}

std::string sqlite_column_text(sqlite3_stmt* st, int col) {
  const unsigned char* t = sqlite3_column_text(st, col);
  return t ? std::string(reinterpret_cast<const char*>(t),
                         static_cast<std::size_t>(sqlite3_column_bytes(st, col)))
           : std::string();
}

const char* sqlite_code_name(int rc) {
  switch (rc & 0xff) {
    case SQLITE_ERROR:
      return "SQLITE_ERROR";
    case SQLITE_PERM:
      return "SQLITE_PERM";
    case SQLITE_ABORT:
      return "SQLITE_ABORT";
    case SQLITE_BUSY:
      return "SQLITE_BUSY";
    case SQLITE_LOCKED:
      return "SQLITE_LOCKED";
    case SQLITE_NOMEM:
      return "SQLITE_NOMEM";
    case SQLITE_READONLY:
      return "SQLITE_READONLY";
    case SQLITE_INTERRUPT:
      return "SQLITE_INTERRUPT";
    case SQLITE_IOERR:
      return "SQLITE_IOERR";
    case SQLITE_CORRUPT:
      return "SQLITE_CORRUPT";
    case SQLITE_FULL:
      return "SQLITE_FULL";
    case SQLITE_CANTOPEN:
      return "SQLITE_CANTOPEN";
    case SQLITE_PROTOCOL:
      return "SQLITE_PROTOCOL";
    case SQLITE_SCHEMA:
      return "SQLITE_SCHEMA";
    case SQLITE_CONSTRAINT:
      return "SQLITE_CONSTRAINT";
    case SQLITE_MISMATCH:
      return "SQLITE_MISMATCH";
    case SQLITE_MISUSE:
      return "SQLITE_MISUSE";
    case SQLITE_NOTADB:
      return "SQLITE_NOTADB";
    default:
      return "SQLITE_?";
  }
}

void sqlite_exec(sqlite3* db, const std::string& path, const char* sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  if (rc != SQLITE_OK) {
    const std::string msg = err ? err : sqlite3_errmsg(db);
    sqlite3_free(err);
    throw std::runtime_error(path + ": " + sql + ": " + msg + " (" + sqlite_code_name(rc) + ")");
  }
}

std::int64_t sqlite_query_int(sqlite3* db, const std::string& path, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK)
    throw std::runtime_error(path + ": cannot prepare " + sql + ": " + sqlite3_errmsg(db));
  SqliteStmt st(raw);
  const int rc = sqlite3_step(st.get());
  if (rc != SQLITE_ROW)
    throw std::runtime_error(path + ": " + sql + ": " + sqlite3_errmsg(db) + " (" + sqlite_code_name(rc) +
                             ")");
  return sqlite3_column_int64(st.get(), 0);
}

}  // namespace urbantoll::store
