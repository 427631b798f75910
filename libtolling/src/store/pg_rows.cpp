// Rows to and from libpq text format.
#include "pg_rows.hpp"

#include <vector>

namespace urbantoll::store {

void add_fix_params(PgParams& p, const FixRecord& r) {
  p.add(r.vehicle);
  p.add(r.time_ns);
  p.add(static_cast<std::int64_t>(r.seq));
  p.add(static_cast<std::int64_t>(r.week));
  for (const double v : {r.tow, r.stamp, r.x, r.y, r.z, r.lat, r.lon, r.h, r.vel_e, r.vel_n, r.vel_u})
    p.add(v);
  p.add(r.status);
  p.add(r.mode);
  p.add(r.hpl);
  p.add(r.vpl);
  p.add(static_cast<std::int64_t>(r.nsat));
  p.add(static_cast<std::int64_t>(r.nsat_in));
  p.add(r.excluded);
  if (r.road.empty())  // NULL road = no roads, as on SQLite
    p.add_null();
  else
    p.add(r.road);
  p.add(r.segment);
  p.add(r.along_m);
  p.add(r.lateral_m);
  p.add(r.road_margin);
}

void add_charge_params(PgParams& p, const charging::ChargeRecord& r) {
  p.add(r.vehicle);
  p.add(r.zone);
  p.add(r.trip);
  p.add(r.start_ns);
  p.add(r.end_ns);
  p.add(r.distance_m);
  p.add(r.amount_minor);
  p.add(r.currency);
  p.add(std::string(charging::to_string(r.evidence)));
  p.add(std::string(charging::to_string(r.status)));
  p.add(r.band);
  p.add(r.vehicle_class);
  p.add(r.detail_json);
  p.add(static_cast<std::int64_t>(r.chain_index));
  p.add(r.prev_hash);
  p.add(r.hash);
}

void read_pg_fix(const PGresult* res, int row, int first, FixRecord& r) {
  int c = first;
  r.vehicle = pg_text(res, row, c++);
  r.time_ns = pg_int(res, row, c++);
  r.seq = static_cast<std::uint64_t>(pg_int(res, row, c++));
  r.week = static_cast<int>(pg_int(res, row, c++));
  for (double* v : {&r.tow, &r.stamp, &r.x, &r.y, &r.z, &r.lat, &r.lon, &r.h, &r.vel_e, &r.vel_n, &r.vel_u})
    *v = pg_double(res, row, c++);
  r.status = pg_text(res, row, c++);
  r.mode = pg_text(res, row, c++);
  r.hpl = pg_double(res, row, c++);
  r.vpl = pg_double(res, row, c++);
  r.nsat = static_cast<int>(pg_int(res, row, c++));
  r.nsat_in = static_cast<int>(pg_int(res, row, c++));
  r.excluded = pg_text(res, row, c++);
  r.road = pg_text(res, row, c++);
  r.segment = pg_text(res, row, c++);
  r.along_m = pg_double(res, row, c++);
  r.lateral_m = pg_double(res, row, c++);
  r.road_margin = pg_double(res, row, c);
}

bool read_pg_charge(const PGresult* res, int row, int first, charging::ChargeRecord& r) {
  int c = first;
  r.vehicle = pg_text(res, row, c++);
  r.zone = pg_text(res, row, c++);
  r.trip = pg_text(res, row, c++);
  r.start_ns = pg_int(res, row, c++);
  r.end_ns = pg_int(res, row, c++);
  r.distance_m = pg_double(res, row, c++);
  r.amount_minor = pg_int(res, row, c++);
  r.currency = pg_text(res, row, c++);
  const bool evidence_ok = charging::parse_evidence(pg_text(res, row, c++), r.evidence);
  const bool status_ok = charging::parse_charge_status(pg_text(res, row, c++), r.status);
  r.band = pg_text(res, row, c++);
  r.vehicle_class = pg_text(res, row, c++);
  r.detail_json = pg_text(res, row, c++);
  r.chain_index = static_cast<std::uint64_t>(pg_int(res, row, c++));
  r.prev_hash = pg_text(res, row, c++);
  r.hash = pg_text(res, row, c);
  return evidence_ok && status_ok;
}

std::string values_list(int rows, int columns, const std::vector<std::string>& casts) {
  std::string sql;
  sql.reserve(static_cast<std::size_t>(rows * columns) * 8);
  int n = 1;
  for (int r = 0; r < rows; ++r) {
    sql += r ? ",(" : "(";
    for (int c = 0; c < columns; ++c) {
      if (c) sql += ',';
      sql += '$';
      sql += std::to_string(n++);
      if (!casts.empty()) sql += casts[static_cast<std::size_t>(c)];
    }
    sql += ')';
  }
  return sql;
}

}  // namespace urbantoll::store
