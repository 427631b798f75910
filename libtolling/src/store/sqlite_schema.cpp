// Schema version 4 on SQLite: the fixes table of version 3, unchanged, and the charges table;
// migrations 0/1 -> 4 (re-keyed fixes), 2 -> 4 (road columns), 3 -> 4 (charges added).
#include "sqlite_schema.hpp"

#include <sqlite3.h>

#include <cmath>
#include <stdexcept>

namespace urbantoll::store {
namespace {

// A rowid table (not WITHOUT ROWID): rows (~190 bytes) arrive interleaved across vehicles, so a
// table clustered on (vehicle, time_ns) splits pages all over; measured with 200k rows of 200
// vehicles, 500 per transaction: rowid 5.2 s / 37 MB, WITHOUT ROWID 9.1 s / 34 MB. The key index
// still serves the duplicate read-back (a rare path).
constexpr const char* kCreateFixesV3 =
    "CREATE TABLE fixes(vehicle TEXT NOT NULL, time_ns INTEGER NOT NULL, seq INTEGER NOT NULL, "
    "week INTEGER, tow REAL, stamp REAL, x REAL, y REAL, z REAL, lat REAL, lon REAL, h REAL, "
    "vel_e REAL, vel_n REAL, vel_u REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, nsat INTEGER, "
    "nsat_in INTEGER, excluded TEXT, road TEXT, segment TEXT, along_m REAL, lateral_m REAL, "
    "road_margin REAL, PRIMARY KEY(vehicle, time_ns))";
// Version 2: the same without the map-aided columns (added empty: NULL road = no roads).
constexpr const char* kMigrateV2[] = {
    "ALTER TABLE fixes ADD COLUMN road TEXT", "ALTER TABLE fixes ADD COLUMN segment TEXT",
    "ALTER TABLE fixes ADD COLUMN along_m REAL", "ALTER TABLE fixes ADD COLUMN lateral_m REAL",
    "ALTER TABLE fixes ADD COLUMN road_margin REAL"};
// Version 1 (user_version 0): fixes(vehicle, seq, ...) keyed by (vehicle, seq). Rows that collide
// on the new key keep the first one written (rowid order), as the store does for new rows.
constexpr const char* kMigrateV1 =
    "INSERT OR IGNORE INTO fixes(vehicle, time_ns, seq, week, tow, stamp, x, y, z, lat, lon, h, "
    "vel_e, vel_n, vel_u, status, mode, hpl, vpl, nsat, nsat_in, excluded) "
    "SELECT vehicle, urbantoll_time_ns(week, tow), seq, week, tow, tow, x, y, z, lat, lon, h, 0, 0, 0, "
    "status, mode, hpl, vpl, nsat, 0, excluded FROM fixes_v1 ORDER BY rowid";
// Version 4: the charges, chained per vehicle. The idempotency key is what identifies a charge
// (a re-run of the same trip gives the same key); (vehicle, chain_index) orders the chain and
// serves the per-vehicle reads; (zone, start_ns) serves the audit's zone and day queries.
constexpr const char* kCreateChargesV4[] = {
    "CREATE TABLE charges(vehicle TEXT NOT NULL, zone TEXT NOT NULL, trip TEXT NOT NULL, "
    "start_ns INTEGER NOT NULL, end_ns INTEGER NOT NULL, distance_m REAL NOT NULL, "
    "amount_minor INTEGER NOT NULL, currency TEXT NOT NULL, evidence TEXT NOT NULL, "
    "status TEXT NOT NULL, band TEXT NOT NULL, vehicle_class TEXT NOT NULL, detail_json TEXT NOT NULL, "
    "chain_index INTEGER NOT NULL, prev_hash TEXT NOT NULL, hash TEXT NOT NULL, "
    "UNIQUE(vehicle, trip, zone, start_ns, band, evidence), UNIQUE(vehicle, chain_index))",
    "CREATE INDEX charges_zone_start ON charges(zone, start_ns)",
    "CREATE INDEX charges_start ON charges(start_ns)"};

/// The key of version 1 rows, as the server computes it for new ones.
std::int64_t epoch_time_ns(int week, double tow) {
  return week >= 0 ? std::llround((week * 604800 + tow) * 1e9) : std::llround(tow * 1e9);
}

void sql_time_ns(sqlite3_context* ctx, int, sqlite3_value** argv) {
  const int week = sqlite3_value_type(argv[0]) == SQLITE_NULL ? -1 : sqlite3_value_int(argv[0]);
  sqlite3_result_int64(ctx, epoch_time_ns(week, sqlite3_value_double(argv[1])));
}

// Fixes from an older version to version 3's table (in the open transaction).
void migrate_fixes(sqlite3* db, const std::string& path, std::int64_t version) {
  if (version == 3) return;
  if (version == 2) {
    for (const char* sql : kMigrateV2) sqlite_exec(db, path, sql);
    return;
  }
  const bool v1 =
      sqlite_query_int(db, path,
                       "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name = 'fixes'") > 0;
  if (v1 && sqlite_query_int(db, path,
                             "SELECT count(*) FROM pragma_table_info('fixes') WHERE name IN "
                             "('vehicle', 'seq', 'week', 'tow')") != 4)
    throw std::runtime_error(path + ": table fixes has an unknown layout (user_version " +
                             std::to_string(version) + "); refusing to use it");
  if (v1) sqlite_exec(db, path, "ALTER TABLE fixes RENAME TO fixes_v1");
  sqlite_exec(db, path, kCreateFixesV3);
  if (!v1) return;
  sqlite_exec(db, path, kMigrateV1);
  sqlite_exec(db, path, "DROP TABLE fixes_v1");
}

void migrate_in_transaction(sqlite3* db, const std::string& path) {
  const std::int64_t version = sqlite_query_int(db, path, "PRAGMA user_version");
  if (version == kSqliteSchemaVersion) return;  // another connection migrated meanwhile
  if (version > kSqliteSchemaVersion)
    throw std::runtime_error(path + ": schema version " + std::to_string(version) +
                             " is newer than this program's (" + std::to_string(kSqliteSchemaVersion) +
                             "); refusing to use it");
  migrate_fixes(db, path, version);
  for (const char* sql : kCreateChargesV4) sqlite_exec(db, path, sql);
  sqlite_exec(db, path, ("PRAGMA user_version=" + std::to_string(kSqliteSchemaVersion)).c_str());
}

}  // namespace

void migrate_sqlite_schema(sqlite3* db, const std::string& path) {
  const std::int64_t version = sqlite_query_int(db, path, "PRAGMA user_version");
  if (version == kSqliteSchemaVersion) return;
  if (version > kSqliteSchemaVersion)
    throw std::runtime_error(path + ": schema version " + std::to_string(version) +
                             " is newer than this program's (" + std::to_string(kSqliteSchemaVersion) +
                             "); refusing to use it");
  if (sqlite3_create_function(db, "urbantoll_time_ns", 2, SQLITE_UTF8 | SQLITE_DETERMINISTIC, nullptr,
                              sql_time_ns, nullptr, nullptr) != SQLITE_OK)
    throw std::runtime_error(path + ": " + sqlite3_errmsg(db));
  sqlite_exec(db, path, "BEGIN IMMEDIATE");
  try {
    migrate_in_transaction(db, path);
    sqlite_exec(db, path, "COMMIT");
  } catch (...) {
    sqlite3_exec(db, "ROLLBACK", nullptr, nullptr, nullptr);
    throw;
  }
}

}  // namespace urbantoll::store
