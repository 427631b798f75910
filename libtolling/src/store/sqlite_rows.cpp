// Charge and fix rows to and from SQLite statements.
#include "sqlite_rows.hpp"

#include <sqlite3.h>

namespace urbantoll::store {
namespace {

void bind_text(sqlite3_stmt* st, int col, const std::string& s) {
  sqlite3_bind_text(st, col, s.data(), static_cast<int>(s.size()), SQLITE_STATIC);
}

}  // namespace

void bind_charge(sqlite3_stmt* st, int first, const charging::ChargeRecord& r) {
  int c = first;
  bind_text(st, c++, r.vehicle);
  bind_text(st, c++, r.zone);
  bind_text(st, c++, r.trip);
  sqlite3_bind_int64(st, c++, r.start_ns);
  sqlite3_bind_int64(st, c++, r.end_ns);
  sqlite3_bind_double(st, c++, r.distance_m);
  sqlite3_bind_int64(st, c++, r.amount_minor);
  bind_text(st, c++, r.currency);
  sqlite3_bind_text(st, c++, charging::to_string(r.evidence), -1, SQLITE_STATIC);
  sqlite3_bind_text(st, c++, charging::to_string(r.status), -1, SQLITE_STATIC);
  bind_text(st, c++, r.band);
  bind_text(st, c++, r.vehicle_class);
  bind_text(st, c++, r.detail_json);
  sqlite3_bind_int64(st, c++, static_cast<sqlite3_int64>(r.chain_index));
  bind_text(st, c++, r.prev_hash);
  bind_text(st, c, r.hash);
}

bool read_charge(sqlite3_stmt* st, int first, charging::ChargeRecord& r) {
  int c = first;
  r.vehicle = sqlite_column_text(st, c++);
  r.zone = sqlite_column_text(st, c++);
  r.trip = sqlite_column_text(st, c++);
  r.start_ns = sqlite3_column_int64(st, c++);
  r.end_ns = sqlite3_column_int64(st, c++);
  r.distance_m = sqlite3_column_double(st, c++);
  r.amount_minor = sqlite3_column_int64(st, c++);
  r.currency = sqlite_column_text(st, c++);
  const bool evidence_ok = charging::parse_evidence(sqlite_column_text(st, c++), r.evidence);
  const bool status_ok = charging::parse_charge_status(sqlite_column_text(st, c++), r.status);
  r.band = sqlite_column_text(st, c++);
  r.vehicle_class = sqlite_column_text(st, c++);
  r.detail_json = sqlite_column_text(st, c++);
  r.chain_index = static_cast<std::uint64_t>(sqlite3_column_int64(st, c++));
  r.prev_hash = sqlite_column_text(st, c++);
  r.hash = sqlite_column_text(st, c);
  return evidence_ok && status_ok;
}

void read_fix(sqlite3_stmt* st, int first, FixRecord& r) {
  int c = first;
  r.vehicle = sqlite_column_text(st, c++);
  r.time_ns = sqlite3_column_int64(st, c++);
  r.seq = static_cast<std::uint64_t>(sqlite3_column_int64(st, c++));
  r.week = sqlite3_column_int(st, c++);
  for (double* v : {&r.tow, &r.stamp, &r.x, &r.y, &r.z, &r.lat, &r.lon, &r.h, &r.vel_e, &r.vel_n, &r.vel_u})
    *v = sqlite3_column_double(st, c++);
  r.status = sqlite_column_text(st, c++);
  r.mode = sqlite_column_text(st, c++);
  r.hpl = sqlite3_column_double(st, c++);
  r.vpl = sqlite3_column_double(st, c++);
  r.nsat = sqlite3_column_int(st, c++);
  r.nsat_in = sqlite3_column_int(st, c++);
  r.excluded = sqlite_column_text(st, c++);
  r.road = sqlite_column_text(st, c++);
  r.segment = sqlite_column_text(st, c++);
  r.along_m = sqlite3_column_double(st, c++);
  r.lateral_m = sqlite3_column_double(st, c++);
  r.road_margin = sqlite3_column_double(st, c);
}

}  // namespace urbantoll::store
