#!/usr/bin/env bash
# The main job on embedded defaults.
#  1. Accuracy: positions the real Hong Kong 2019 urban drive (GPS + BeiDou) with `urbantoll solve`
#     and prints the accuracy table against the SPAN-CPT ground truth.
#  2. The service: starts `urbantoll serve` (SQLite store, Fast DDS on loopback) in the background,
#     replays the same drive as a small fleet with `urbantoll replay`, waits for the fixes, prints a
#     summary and the accuracy of one vehicle's fixes received over DDS, then stops the server (SIGTERM).
#  3. The charging city: a simulated fleet on the London St George's map across the Congestion
#     Charge Zone, over DDS to `urbantoll serve` with roads, derived Urban Trench sections, zones and
#     a tariff; charges per vehicle and zone against the simulator's truth, chains verified, one
#     trip's HTML report written.
# Environment: URBANTOLL_BIN (build/bin), URBANTOLL_OUT (out/), URBANTOLL_DOMAIN (DDS domain, 0),
# URBANTOLL_VEHICLES (5), URBANTOLL_SPEED (200 x real time, or max), URBANTOLL_METRICS_PORT (9464),
# URBANTOLL_LONDON_VEHICLES (10).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${URBANTOLL_BIN:-$here/build/bin}
data=$here/tests/data/urbannav-hk-tst-2019-drive
out=${URBANTOLL_OUT:-$here/out}
domain=${URBANTOLL_DOMAIN:-0}
vehicles=${URBANTOLL_VEHICLES:-5}
speed=${URBANTOLL_SPEED:-200}
metrics_port=${URBANTOLL_METRICS_PORT:-9464}
nav=$data/hksc1180.19n,$data/hksc1180.19b
mkdir -p "$out"

echo "== urbantoll solve: Hong Kong, Hung Hom -> Tsim Sha Tsui, u-blox M8T, 1760 epochs"
"$bin/urbantoll" solve --obs "$data/COM3_190428_124409.obs" --nav "$nav" --out "$out/hk-2019-fixes.csv"
"$bin/urbantoll" solve --quiet --obs "$data/COM3_190428_124409.obs" --nav "$nav" --mode spp \
  --out "$out/hk-2019-fixes-spp.csv"
echo
echo "== urbantoll eval: plain least squares (--mode spp), for reference"
"$bin/urbantoll" eval --fixes "$out/hk-2019-fixes-spp.csv" --truth "$data/groundTruth_TST.csv"
echo
echo "== urbantoll eval: default mode (track: robust single-epoch fixes + Doppler-aided tracking)"
"$bin/urbantoll" eval --fixes "$out/hk-2019-fixes.csv" --truth "$data/groundTruth_TST.csv"
echo
echo "fixes written to $out/hk-2019-fixes.csv (CSV columns: docs/cli.md)"
echo

# --- The service: server + fleet replay over DDS on this machine -------------------------------
db=$out/urbantoll-demo.db
rm -f "$db" "$db-wal" "$db-shm"
echo "== urbantoll serve: SQLite $db, DDS domain $domain, metrics http://127.0.0.1:$metrics_port/metrics"
"$bin/urbantoll" serve --domain "$domain" --db "$db" --metrics-port "$metrics_port" > "$out/serve.log" 2>&1 &
server_pid=$!
stop_server() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2> /dev/null; then
    kill -TERM "$server_pid" 2> /dev/null || true
    wait "$server_pid" 2> /dev/null || true
  fi
  server_pid=""
}
trap stop_server EXIT
sleep 1
kill -0 "$server_pid" 2> /dev/null || { cat "$out/serve.log"; echo "demo: the server did not start" >&2; exit 1; }

echo "== urbantoll replay: the Hong Kong drive as a fleet of $vehicles vehicles at $speed x real time"
"$bin/urbantoll" replay --domain "$domain" --source "$data/COM3_190428_124409.obs" --nav "$nav" \
  --vehicles "$vehicles" --speed "$speed" --wait-fixes 30 --out "$out/hk-2019-fleet-veh-0001.csv" \
  --out-vehicle veh-0001 | tee "$out/replay.txt"
summary=$(tail -1 "$out/replay.txt")
metrics=$(curl -sf "http://127.0.0.1:$metrics_port/metrics" || true)
stop_server  # SIGTERM: the server flushes its store and exits
echo
echo "== summary"
python3 - "$summary" "$out/hk-2019-fleet-veh-0001.csv" "$metrics" << 'PY'
import csv, json, sys
s = json.loads(sys.argv[1])
rows = list(csv.DictReader(open(sys.argv[2])))
with_pos = sum(1 for r in rows if r["x"])
checked = sum(1 for r in rows if r["status"] in ("valid", "excluded"))
print(f"vehicles            {s['vehicles']}")
print(f"epochs published    {s['published']} ({s['epochs_per_s']:.0f} epochs/s)")
print(f"fixes received      {s['fixes_received']} (lost {s['lost']})")
print(f"latency epoch->fix  p50 {s['latency_p50_ms']:.1f} ms, p99 {s['latency_p99_ms']:.1f} ms")
if rows:
    print(f"availability        veh-0001: {100.0 * with_pos / len(rows):.1f}% of {len(rows)} epochs with a position, "
          f"{100.0 * checked / len(rows):.1f}% integrity-checked")
for line in sys.argv[3].splitlines():
    if line.startswith(("urbantoll_epochs_received_total", "urbantoll_fixes_stored_total", "urbantoll_fixes_published_total")):
        print(f"server              {line}")
PY
echo
echo "== urbantoll eval: veh-0001's fixes as received over DDS"
"$bin/urbantoll" eval --fixes "$out/hk-2019-fleet-veh-0001.csv" --truth "$data/groundTruth_TST.csv"
echo
if command -v sqlite3 > /dev/null; then
  echo "database: $db ($(sqlite3 "$db" 'select count(*) from fixes') fix rows; server log $out/serve.log)"
else
  echo "database: $db (server log $out/serve.log)"
fi
echo

# --- The charging city: a simulated fleet crossing the London Congestion Charge Zone -----------
# Roads and buildings of St George's Circus (OSM), Urban Trench sections derived from them, the
# CCZ (TfL) and an example per-km tariff; the fleet published over DDS to `serve`, which positions
# (track + trench; the roads feed the route decoder whose route is charged), charges and stores;
# the audit prints the charges, verifies the chains and writes one trip's HTML report; the
# charged metres are compared with the simulator's truth.
london=$here/tests/data/osm-london-st-georges/st_georges_cycletrack.osm
gps_nav=$here/tests/data/rtklib-static-2005/brdc1820.10n
zones=$here/tests/data/zones/london-ccz/london-ccz.json
tariff=$here/deploy/examples/london-ccz-tariff.json
fleet=${URBANTOLL_LONDON_VEHICLES:-10}
seed=21  # not a seed of the tests or of bench/tolling_eval.py's held-out fleet
tolling=$out/tolling
sim_out=$tolling/random-s$seed  # bench/tolling_eval.py's run folder: it reuses this simulation
rm -rf "$tolling"
echo "== urbantoll sim: $fleet vehicles x 300 s on London St George's (GPS), across the CCZ boundary"
"$bin/urbantoll" sim --city "$london" --nav "$gps_nav" --systems G --duration 300 --vehicles "$fleet" \
  --seed "$seed" --start 2010-07-01T08:00:00 --out "$sim_out" --quiet
"$bin/urbantoll" trench derive --city "$london" --out "$tolling/sections.geojson" 2> "$out/trench-derive.log"
ldb=$out/london-demo.db
rm -f "$ldb" "$ldb-wal" "$ldb-shm"
echo "== urbantoll serve --roads --trench --zones --tariffs: SQLite $ldb, DDS domain $domain"
"$bin/urbantoll" serve --domain "$domain" --db "$ldb" --metrics-port "$metrics_port" --systems G \
  --roads "$london" --trench "$tolling/sections.geojson" --zones "$zones" --tariffs "$tariff" \
  > "$out/serve-london.log" 2>&1 &
server_pid=$!
sleep 1
kill -0 "$server_pid" 2> /dev/null || { cat "$out/serve-london.log"; echo "demo: the server did not start" >&2; exit 1; }
sources=()
for f in "$sim_out"/sim-*.obs; do sources+=("$f"); done
"$bin/urbantoll" replay --domain "$domain" --source "${sources[@]}" --id-prefix sim --nav "$gps_nav" \
  --systems G --speed "$speed" --wait-fixes 30 > "$out/replay-london.txt"
stop_server  # SIGTERM: open trips close, their charges are stored
grep "^serve: charges" "$out/serve-london.log" || true
echo
echo "== urbantoll audit charges (first lines; all in $out/london-charges.csv)"
"$bin/urbantoll" audit charges --db "$ldb" --format csv > "$out/london-charges.csv"
head -6 "$out/london-charges.csv"
echo
echo "== urbantoll audit integrity"
"$bin/urbantoll" audit integrity --db "$ldb" --format table
echo
echo "== urbantoll audit verify"
"$bin/urbantoll" audit verify --db "$ldb"
echo
echo "== charged distance per vehicle against the simulator's truth (bench/tolling_eval.py)"
python3 "$here/bench/tolling_eval.py" "$bin" "$here/tests/data" "$tolling" --seeds "$seed" --vehicles "$fleet" \
  --duration 300 --outside-vehicles 0 --boundary-vehicles 0 --crossing-vehicles 0 \
  --charges "$out/london-charges.csv" 2> "$out/tolling-eval.log"
read -r trip_vehicle trip_id < <(python3 - "$out/london-charges.csv" << 'PY'
import csv, sys
rows = [r for r in csv.DictReader(open(sys.argv[1])) if float(r["distance_m"]) > 0]
best = max(rows, key=lambda r: float(r["distance_m"])) if rows else None
print(best["vehicle"], best["trip"]) if best else print("- -")
PY
)
if [ "$trip_vehicle" != "-" ]; then
  "$bin/urbantoll" audit report --db "$ldb" --vehicle "$trip_vehicle" --trip "$trip_id" --roads "$london" \
    --zones "$zones" --out "$out/trip-report.html"
  echo
  echo "trip report ($trip_vehicle, trip $trip_id): $out/trip-report.html (open it in a browser)"
fi
echo "database: $ldb; server log $out/serve-london.log"
