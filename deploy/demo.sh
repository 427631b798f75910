#!/usr/bin/env bash
# The main job on embedded defaults.
#  1. Accuracy: positions the real Hong Kong 2019 urban drive (GPS + BeiDou) with `urbantoll solve`
#     and prints the accuracy table against the SPAN-CPT ground truth.
#  2. The service: starts `urbantoll serve` (SQLite store, Fast DDS on loopback) in the background,
#     replays the same drive as a small fleet with `urbantoll replay`, waits for the fixes, prints a
#     summary and the accuracy of one vehicle's fixes received over DDS, then stops the server (SIGTERM).
#  3. Map-aided positioning: a simulated vehicle on the London St George's map solved with --roads
#     and --trench (sections derived from the map's buildings); its share of epochs on the true segment.
# Environment: URBANTOLL_BIN (build/bin), URBANTOLL_OUT (out/), URBANTOLL_DOMAIN (DDS domain, 0),
# URBANTOLL_VEHICLES (5), URBANTOLL_SPEED (200 x real time, or max), URBANTOLL_METRICS_PORT (9464).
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

# --- Map-aided positioning: a simulated vehicle on the London St George's map -------------------
london=$here/tests/data/osm-london-st-georges/st_georges_cycletrack.osm
gps_nav=$here/tests/data/rtklib-static-2005/brdc1820.10n
sim_out=$out/london-sim
echo "== urbantoll sim + solve --roads --trench: 2 vehicles x 120 s on London St George's (GPS)"
"$bin/urbantoll" sim --city "$london" --nav "$gps_nav" --systems G --duration 120 --vehicles 2 --seed 5 \
  --out "$sim_out" --quiet
"$bin/urbantoll" trench derive --city "$london" --out "$sim_out/sections.derived.geojson" 2> "$out/trench-derive.log"
"$bin/urbantoll" solve --quiet --obs "$sim_out/sim-0001.obs" --nav "$gps_nav" --systems G \
  --roads "$london" --trench "$sim_out/sections.derived.geojson" --out "$out/london-map-fixes.csv"
python3 - "$out/london-map-fixes.csv" "$sim_out/sim-0001.truth.csv" << 'PY'
import csv, sys
fixes = {round(float(r["tow"]), 3): r for r in csv.DictReader(open(sys.argv[1]))}
truth = list(csv.DictReader(open(sys.argv[2])))
on = sum(1 for t in truth if fixes.get(round(float(t["tow"]), 3), {}).get("segment") == t["segment"])
matched = sum(1 for r in fixes.values() if r["road"] == "matched")
print(f"map-aided           sim-0001: {matched} of {len(fixes)} epochs matched to a road segment, "
      f"{100.0 * on / len(truth):.1f}% on the simulator's true segment")
print(f"                    fixes with segment, along_m, lateral_m, road_margin: {sys.argv[1]}")
PY
