// A libpq connection as the PostgreSQL stores use it: connect by URL (errors name the URL with its
// password redacted), run statements with text parameters, and the schema with its migrations.
#pragma once

#include <libpq-fe.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace urbantoll::store {

struct PgConnCloser {
  void operator()(PGconn* c) const { PQfinish(c); }
};
struct PgResultClear {
  void operator()(PGresult* r) const { PQclear(r); }
};
using PgConn = std::unique_ptr<PGconn, PgConnCloser>;
using PgResult = std::unique_ptr<PGresult, PgResultClear>;

inline constexpr int kPgSchemaVersion = 4;

/// Text parameters of one statement; std::nullopt is SQL NULL.
class PgParams {
 public:
  void add(std::string v) { values_.emplace_back(std::move(v)); }
  void add_null() { values_.emplace_back(std::nullopt); }
  void add(std::int64_t v) { values_.emplace_back(std::to_string(v)); }
  /// Shortest text that reads back to the same double ("%.17g").
  void add(double v);
  void clear() { values_.clear(); }
  std::size_t size() const { return values_.size(); }
  std::vector<const char*> pointers() const;

 private:
  std::vector<std::optional<std::string>> values_;
};

/// Connects (URL or keyword/value string, as PQconnectdb takes it; `application` becomes
/// fallback_application_name); throws std::runtime_error naming the redacted URL.
PgConn pg_connect(const std::string& url, const char* application);

/// Runs `sql`; on success returns the result, on failure nullptr with `error` set (the server's
/// message, the redacted database named by `where`).
PgResult pg_exec(PGconn* c, const std::string& sql, const PgParams& params, const std::string& where,
                 std::string& error);
/// The same without parameters.
PgResult pg_exec(PGconn* c, const std::string& sql, const std::string& where, std::string& error);
/// The same, throwing std::runtime_error on failure.
PgResult pg_exec_or_throw(PGconn* c, const std::string& sql, const std::string& where);

/// Creates or migrates the schema (table schema_version; version 4: fixes and charges) in one
/// transaction under an advisory lock (two stores opening at once migrate once); throws on a
/// newer version or an error.
void migrate_pg_schema(PGconn* c, const std::string& where);

/// The text of a result cell ("" for NULL).
std::string pg_text(const PGresult* r, int row, int col);
std::int64_t pg_int(const PGresult* r, int row, int col);
double pg_double(const PGresult* r, int row, int col);

}  // namespace urbantoll::store
