#!/usr/bin/env bash
# Map-aided positioning end to end: two simulated vehicles on the London OSM map, `urbantoll serve
# --roads` + `replay` over DDS give the same fixes and the same road segments (after the decoder's
# revision) as the offline `solve --roads`, epoch by epoch, over DDS and in the store; /metrics
# counts the matched epochs; the same with the Urban Trench (sections derived from the map) too; a
# broken roads file is refused at start, naming the file.
# Usage: e2e_roads.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
nav=$data/rtklib-static-2005/brdc1820.10n
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
domain=63
server_test_scratch  # $work, $server_pid, $port; cleaned up on exit

"$bin/urbantoll" sim --city "$osm" --systems G --nav "$nav" --duration 60 --vehicles 2 --seed 3 \
  --out "$work/sim" --quiet
obs1=$work/sim/sim-0001.obs
obs2=$work/sim/sim-0002.obs
sections=$work/sections.geojson
"$bin/urbantoll" trench derive --city "$osm" --out "$sections" 2> "$work/derive.log"

# roads_run NAME [options...]: solve each vehicle offline and serve both over DDS with the same
# options; the fixes and segments must agree per epoch over DDS, in the store and in /metrics.
roads_run() {
  local name=$1
  shift
  local w=$work/$name
  mkdir -p "$w"
  # Offline: each vehicle on its own, then both in the replay's order (vehicle, then sequence).
  "$bin/urbantoll" solve --quiet --obs "$obs1" --nav "$nav" "$@" --out "$w/solve1.csv"
  "$bin/urbantoll" solve --quiet --obs "$obs2" --nav "$nav" "$@" --out "$w/solve2.csv"
  { cat "$w/solve1.csv"; tail -n +2 "$w/solve2.csv"; } > "$w/solve.csv"
  local matched total
  read -r matched total < <(python3 -c "import csv,sys; r=list(csv.DictReader(open(sys.argv[1]))); print(sum(x['road'] == 'matched' for x in r), len(r))" "$w/solve.csv")
  [ "$matched" -gt $((total / 2)) ] && ok "$name: solve matched $matched of $total epochs to a segment" ||
    bad "$name: solve matched only $matched of $total epochs"

  "$bin/urbantoll" serve --domain $domain --db "$w/db" --metrics-port "$port" --duration 120 "$@" \
    > "$w/serve.log" 2>&1 &
  server_pid=$!
  for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done
  timeout 90 "$bin/urbantoll" replay --domain $domain --settle 2 --source "$obs1" "$obs2" --nav "$nav" \
    --out "$w/replay.csv" --wait-fixes 30 > "$w/replay.out" 2> "$w/replay.err" ||
    { cat "$w/replay.err"; exit 1; }
  if same_fixes "$w/solve.csv" "$w/replay.csv" roads; then
    ok "$name: serve's fixes and segments over DDS identical to solve's"
  else
    bad "$name: serve's fixes or segments differ from solve's"
  fi
  local metrics served early
  metrics=$(curl -sf "http://127.0.0.1:$port/metrics")
  served=$(awk '$1 == "urbantoll_road_epochs_total{state=\"matched\"}" {print $2}' <<< "$metrics")
  [ "${served:-0}" -eq "$matched" ] && ok "$name: /metrics counts $served matched epochs, as solve" ||
    bad "$name: /metrics: ${served:-none} matched epochs, solve $matched"
  early=$(awk '$1 == "urbantoll_road_fixes_released_early_total" {print $2}' <<< "$metrics")
  [ "${early:-0}" -eq 10 ] && ok "$name: the last 5 held fixes of each vehicle released once it went quiet" ||
    bad "$name: ${early:-no} fixes released early, expected 10 (2 vehicles x lag 5)"
  grep -q "serve: roads:" "$w/serve.log" && ok "$name: serve logs the roads it loaded" || bad "$name: no roads line in the log"
  stop_bounded "$server_pid" || bad "$name: server did not stop cleanly"
  server_pid=""

  # The store keeps the same segments, along and lateral.
  if python3 - "$w/solve.csv" "$w/db" << 'PY'; then ok "$name: the store holds solve's segments per epoch"; else bad "$name: stored segments differ"; fi
import csv, sqlite3, sys
solve = list(csv.DictReader(open(sys.argv[1])))
rows = sqlite3.connect(sys.argv[2]).execute(
    "SELECT week, tow, coalesce(road, ''), segment, along_m, lateral_m FROM fixes ORDER BY vehicle, time_ns").fetchall()
assert len(rows) == len(solve), f"{len(rows)} stored, {len(solve)} solved"
for r, (week, tow, road, seg, along, lateral) in zip(solve, rows):
    assert (r["week"], r["tow"]) == (str(week), f"{tow:.3f}"), (r["tow"], tow)
    assert (r["road"], r["segment"]) == (road, seg), (r["tow"], r["segment"], seg)
    if seg:
        assert abs(float(r["along_m"]) - along) <= 0.011 and abs(float(r["lateral_m"]) - lateral) <= 0.011
PY
}
roads_run roads --roads "$osm"
roads_run roads+trench --roads "$osm" --trench "$sections"

# Shutdown releases the held fixes: the server stops right after the replay, before its vehicles
# count as quiet (5 s), and still stores a fix for every epoch it took.
w=$work/shutdown
mkdir -p "$w"
"$bin/urbantoll" serve --domain $domain --db "$w/db" --metrics-port "$port" --duration 120 --roads "$osm" \
  > "$w/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done
timeout 90 "$bin/urbantoll" replay --domain $domain --settle 2 --source "$obs1" "$obs2" --nav "$nav" \
  --wait-fixes 0 > "$w/replay.out" 2> "$w/replay.err" || { cat "$w/replay.err"; exit 1; }
sleep 1
stop_bounded "$server_pid" || bad "shutdown: server did not stop cleanly"
server_pid=""
read -r taken stored < <(sed -n 's/^serve: epochs \([0-9]*\),.* stored \([0-9]*\),.*/\1 \2/p' "$w/serve.log")
[ "${taken:-0}" -gt 0 ] && [ "$stored" -eq "$taken" ] &&
  ok "shutdown: a fix stored for each of the $taken epochs taken (held fixes released at stop)" ||
  bad "shutdown: ${stored:-?} fixes stored of ${taken:-?} epochs"

# A broken roads file is refused at start, naming the file.
printf '{"type":"FeatureCollection","features":[{"type":"Feature"' > "$work/broken-roads.geojson"
if timeout 30 "$bin/urbantoll" serve --domain $domain --db "$work/db2" --metrics-port 0 --duration 5 \
  --roads "$work/broken-roads.geojson" > "$work/bad.log" 2>&1; then
  bad "serve started with a broken roads file"
else
  grep -q "broken-roads.geojson" "$work/bad.log" && ok "serve refuses a broken roads file: $(grep -m1 broken-roads "$work/bad.log")" ||
    bad "unclear error: $(cat "$work/bad.log")"
fi
[ "$fail" -eq 0 ] || { for l in "$work"/*/serve.log; do echo "$l:"; tail -20 "$l"; done; exit 1; }
echo "e2e_roads: serve --roads gives solve's segments, over DDS and in the store"
