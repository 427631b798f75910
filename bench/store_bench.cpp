// Sustained write rates of the stores: fixes and charges into SQLite and (with --pg URL) into
// PostgreSQL; each run a fresh database, rows/s from the first append to the flush that commits
// the last row; medians over repetitions. bench/store_bench.sh starts a throw-away PostgreSQL.
#include <libpq-fe.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "tolling/store/pg_charge_store.hpp"
#include "tolling/store/pg_fix_store.hpp"
#include "tolling/store/sqlite_charge_store.hpp"
#include "tolling/store/sqlite_fix_store.hpp"

namespace {

using namespace urbantoll;
using Clock = std::chrono::steady_clock;

struct Args {
  std::string pg;  // a server URL (database "postgres"): each run creates its own database
  int fixes = 200000, charges = 20000, vehicles = 50, reps = 3;
  std::size_t batch = 1000;  // rows per transaction at most (the stores' default)
};

store::FixRecord fix(int i, int vehicles) {
  store::FixRecord r;
  r.vehicle = "veh-" + std::to_string(i % vehicles);
  r.time_ns = 1400000000000000000LL + static_cast<std::int64_t>(i / vehicles) * 100000000LL;  // 10 Hz
  r.seq = static_cast<std::uint64_t>(i / vehicles);
  r.week = 2408;
  r.tow = 1000.0 + i * 0.1;
  r.x = 3978000.123;
  r.y = -8000.456;
  r.z = 4968000.789;
  r.lat = 51.5 + i * 1e-7;
  r.lon = -0.12;
  r.h = 45.0;
  r.status = "valid";
  r.mode = "track";
  r.hpl = 4.5;
  r.vpl = 7.5;
  r.nsat = 9;
  r.nsat_in = 12;
  r.excluded = "G05 E11";
  r.road = "matched";
  r.segment = "4256:3";
  r.along_m = 12.5;
  return r;
}

charging::ChargeRecord charge(int i, int vehicles) {
  charging::ChargeRecord r;
  r.vehicle = "veh-" + std::to_string(i % vehicles);
  r.zone = i % 2 ? "ulez" : "ccz";
  r.trip = "2026-03-02T08:00:00Z";
  r.start_ns = 1456000000000000000LL + static_cast<std::int64_t>(i / vehicles) * 60000000000LL;
  r.end_ns = r.start_ns + 30000000000LL;
  r.distance_m = 812.345;
  r.amount_minor = 125;
  r.currency = "GBP";
  r.band = "weekday-day";
  r.vehicle_class = "car";
  r.detail_json = R"({"fixes": 42, "path": [{"segment": "4256:3", "from_m": 0.0, "to_m": 812.3}]})";
  return r;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// rows/s of one run: `make` opens a store on a fresh database, `append(i)` queues row i, `flush`.
template <class Store>
double run(const std::function<std::unique_ptr<Store>()>& make, int rows,
           const std::function<void(Store&, int)>& append) {
  auto store = make();
  const auto t0 = Clock::now();
  for (int i = 0; i < rows; ++i) append(*store, i);
  if (!store->flush(std::chrono::minutes(10))) {
    std::fprintf(stderr, "store_bench: flush timed out\n");
    std::exit(1);
  }
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  if (store->stored() != static_cast<std::uint64_t>(rows)) {
    std::fprintf(stderr, "store_bench: stored %llu of %d rows\n",
                 static_cast<unsigned long long>(store->stored()), rows);
    std::exit(1);
  }
  return rows / s;
}

std::string fresh_sqlite(int rep) {
  const auto path = std::filesystem::temp_directory_path() / ("store_bench_" + std::to_string(rep) + ".db");
  for (const char* s : {"", "-wal", "-shm"}) std::filesystem::remove(path.string() + s);
  return path.string();
}

std::string fresh_pg(const std::string& server_url, int rep) {
  const std::string name = "bench_" + std::to_string(rep);
  PGconn* c = PQconnectdb(server_url.c_str());
  PQsetNoticeProcessor(
      c, [](void*, const char*) {}, nullptr);
  PQclear(PQexec(c, ("DROP DATABASE IF EXISTS " + name).c_str()));
  PGresult* r = PQexec(c, ("CREATE DATABASE " + name).c_str());
  const bool ok = PQresultStatus(r) == PGRES_COMMAND_OK;
  PQclear(r);
  PQfinish(c);
  if (!ok) {
    std::fprintf(stderr, "store_bench: cannot create database %s\n", name.c_str());
    std::exit(1);
  }
  const std::size_t slash = server_url.rfind('/');
  return server_url.substr(0, slash + 1) + name;
}

void report(const char* what, int rows, const std::vector<double>& rates) {
  std::printf("%-24s %7d rows  median %9.0f rows/s  (runs:", what, rows, median(rates));
  for (double r : rates) std::printf(" %.0f", r);
  std::printf(")\n");
}

void bench(const Args& a, bool pg) {
  std::vector<double> fixes, charges, fixes_values;
  for (int rep = 0; rep < a.reps; ++rep) {
    if (pg)  // the other PostgreSQL write method, for comparison (a database of its own)
      fixes_values.push_back(run<store::FixStore>(
          [&] {
            store::PgFixStoreOptions o;
            o.batch_rows = a.batch;
            o.max_queued_rows = std::max<std::size_t>(o.max_queued_rows, 4 * a.batch);
            return std::make_unique<store::PgFixStore>(fresh_pg(a.pg, a.reps + rep), o,
                                                       store::PgWriteMethod::Values);
          },
          a.fixes, [&](store::FixStore& s, int i) { s.append(fix(i, a.vehicles)); }));
    const std::string db = pg ? fresh_pg(a.pg, rep) : fresh_sqlite(rep);
    fixes.push_back(run<store::FixStore>(
        [&]() -> std::unique_ptr<store::FixStore> {
          if (pg) {
            store::PgFixStoreOptions o;
            o.batch_rows = a.batch;
            o.max_queued_rows = std::max<std::size_t>(o.max_queued_rows, 4 * a.batch);
            return std::make_unique<store::PgFixStore>(db, o);
          }
          store::SqliteFixStoreOptions o;
          o.batch_rows = a.batch;
          o.max_queued_rows = std::max<std::size_t>(o.max_queued_rows, 4 * a.batch);
          return std::make_unique<store::SqliteFixStore>(db, o);
        },
        a.fixes, [&](store::FixStore& s, int i) { s.append(fix(i, a.vehicles)); }));
    charges.push_back(run<store::ChargeStore>(
        [&]() -> std::unique_ptr<store::ChargeStore> {
          store::ChargeStoreOptions o;
          o.batch_rows = a.batch;
          o.max_queued_rows = std::max<std::size_t>(o.max_queued_rows, 4 * a.batch);
          if (pg) return std::make_unique<store::PgChargeStore>(db, o);
          return std::make_unique<store::SqliteChargeStore>(db, o);
        },
        a.charges, [&](store::ChargeStore& s, int i) { s.append(charge(i, a.vehicles)); }));
    if (!pg) fresh_sqlite(rep);  // removes the files
  }
  report(pg ? "postgres fixes" : "sqlite fixes", a.fixes, fixes);
  if (pg) report("postgres fixes (VALUES)", a.fixes, fixes_values);
  report(pg ? "postgres charges" : "sqlite charges", a.charges, charges);
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i], v = argv[i + 1];
    if (k == "--pg")
      a.pg = v;
    else if (k == "--fixes")
      a.fixes = std::stoi(v);
    else if (k == "--charges")
      a.charges = std::stoi(v);
    else if (k == "--vehicles")
      a.vehicles = std::stoi(v);
    else if (k == "--reps")
      a.reps = std::stoi(v);
    else if (k == "--batch")  // rows per transaction (the stores' batch_rows)
      a.batch = static_cast<std::size_t>(std::stoul(v));
    else {
      std::fprintf(
          stderr,
          "usage: store_bench [--pg URL] [--fixes N] [--charges N] [--vehicles N] [--reps N] [--batch N]\n");
      return 2;
    }
  }
  std::printf("store_bench: %d fixes, %d charges over %d vehicles, %d runs each, default options\n", a.fixes,
              a.charges, a.vehicles, a.reps);
  bench(a, false);
  if (!a.pg.empty()) bench(a, true);
  return 0;
}
