#!/usr/bin/env bash
# Charging end to end: two simulated vehicles on the London OSM map inside the Congestion Charge
# Zone. `solve` on the sim's folder charges them offline; `serve --roads --zones --tariffs` +
# `replay` over DDS stores the same charges (audit charges prints solve's charges.csv line for
# line), chained per vehicle (audit verify: intact; a tampered distance is named); /metrics counts
# them; charging without roads, or with a broken zones file, is refused at start.
# Usage: e2e_charges.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
nav=$data/rtklib-static-2005/brdc1820.10n
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
zones=$data/zones/london-ccz/london-ccz.json
tariff=$root/deploy/examples/london-ccz-tariff.json
domain=67
server_test_scratch  # $work, $server_pid, $port; cleaned up on exit

# As bench/tolling_eval.py simulates a run (its folder name, start in the tariff's hours), so its
# truth oracle can judge the charges.
mkdir -p "$work/eval"
"$bin/urbantoll" sim --city "$osm" --systems G --nav "$nav" --duration 90 --vehicles 2 --seed 3 \
  --start 2010-07-01T08:00:00 --out "$work/eval/random-s3" --quiet
ln -s "$work/eval/random-s3" "$work/sim"
charging=(--mode track --roads "$osm" --zones "$zones" --tariffs "$tariff")

# Offline: the folder form, one vehicle per observation file named by its id.
"$bin/urbantoll" solve --obs "$work/sim" --nav "$nav" "${charging[@]}" --charges "$work/solve.csv" \
  --out "$work/fixes.csv" 2> "$work/solve.err" || { cat "$work/solve.err"; exit 1; }
header=$(head -1 "$work/solve.csv")
[ "$header" = "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence" ] &&
  ok "solve --charges: the documented columns" || bad "solve --charges header: $header"
rows=$(($(wc -l < "$work/solve.csv") - 1))
# Against the simulator's truth (an oracle independent of the C++ code): each vehicle charged
# within 5 % of the metres it drove inside the zone (the fleet target, 1 % at p95, is measured by
# bench/tolling_eval.py over 84 vehicles), none charged outside, none missed.
if python3 "$root/bench/tolling_eval.py" "$bin" "$data" "$work/eval" --seeds 3 --vehicles 2 --duration 90 \
  --outside-vehicles 0 --boundary-vehicles 0 --crossing-vehicles 0 --charges "$work/solve.csv" \
  --json "$work/eval.json" > "$work/eval.md" 2> "$work/eval.log" &&
  python3 - "$work/eval.json" << 'PY'; then ok "solve's charges against the truth: $(cat "$work/eval.verdict")"; else bad "charges against the truth: $(cat "$work/eval.verdict" 2> /dev/null || tail -3 "$work/eval.log")"; fi
import json, os, sys
d = json.load(open(sys.argv[1]))
recs = d["records"]["file"]
bad = [r for r in recs if r["entered"] != r["charged"]]
errs = [(r["vehicle"], round(r["truth_m"], 1), round(r["charged_m"], 1)) for r in recs if r["entered"]]
worst = max((abs(c - t) / t for _, t, c in errs if t >= 50), default=0.0)
verdict = f"truth/charged m {errs}, worst {100 * worst:.2f} %, {len(bad)} false or missed"
open(os.path.join(os.path.dirname(sys.argv[1]), "eval.verdict"), "w").write(verdict)
sys.exit(0 if errs and not bad and worst <= 0.05 else 1)
PY
fixed=$(python3 -c "import csv,sys; print(len({r['vehicle'] for r in csv.DictReader(open(sys.argv[1]))}))" "$work/fixes.csv")
[ "$fixed" -eq 2 ] && ok "solve --out on a folder: one fixes file with both vehicles" || bad "fixes of $fixed vehicles"

# Live: the same vehicles over DDS.
"$bin/urbantoll" serve --domain $domain --db "$work/db" --metrics-port "$port" --duration 120 \
  "${charging[@]}" > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done
timeout 90 "$bin/urbantoll" replay --domain $domain --settle 2 --source "$work/sim/sim-0001.obs" \
  "$work/sim/sim-0002.obs" --id-prefix sim --nav "$nav" --wait-fixes 30 > "$work/replay.out" \
  2> "$work/replay.err" || { cat "$work/replay.err"; exit 1; }
grep -q "serve: charging:" "$work/serve.log" && ok "serve logs the charging it loaded" || bad "no charging line in the log"
stop_bounded "$server_pid" || bad "server did not stop cleanly"
server_pid=""
grep -q "serve: charges stored $rows," "$work/serve.log" && ok "serve: $rows charges stored (trips closed at stop)" ||
  bad "serve: $(grep 'serve: charges' "$work/serve.log" || echo 'no charges line'), solve $rows"

"$bin/urbantoll" audit charges --db "$work/db" --format csv > "$work/audit.csv"
if diff <(sort "$work/solve.csv") <(sort "$work/audit.csv") > "$work/diff.txt"; then
  ok "audit charges: the store holds solve's charges, line for line"
else
  bad "stored charges differ from solve's: $(head -6 "$work/diff.txt")"
fi
if "$bin/urbantoll" audit verify --db "$work/db" > "$work/verify.out" 2>&1; then
  ok "audit verify: chains intact"
else
  bad "audit verify on an untouched store: $(cat "$work/verify.out")"
fi
sqlite3 "$work/db" "UPDATE charges SET distance_m = distance_m + 1 WHERE vehicle = 'sim-0002' AND chain_index = 1"
set +e
"$bin/urbantoll" audit verify --db "$work/db" > "$work/tampered.out" 2>&1
rc=$?
set -e
[ "$rc" -eq 3 ] && grep -q "sim-0002" "$work/tampered.out" &&
  ok "audit verify: a tampered distance breaks sim-0002's chain (exit 3)" ||
  bad "audit verify after tampering: exit $rc, $(cat "$work/tampered.out")"

# Refused at start: charging without roads; a broken zones file, named.
if timeout 30 "$bin/urbantoll" serve --domain $domain --db "$work/db2" --metrics-port 0 --duration 5 \
  --zones "$zones" --tariffs "$tariff" > "$work/noroads.log" 2>&1; then
  bad "serve charged without --roads"
else
  grep -q "needs --roads" "$work/noroads.log" && ok "charging without --roads refused" || bad "unclear: $(tail -1 "$work/noroads.log")"
fi
printf '{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"Polygon","coordinates":[[[0,0],[1' \
  > "$work/broken-zones.geojson"
if timeout 30 "$bin/urbantoll" solve --obs "$work/sim" --nav "$nav" --roads "$osm" --zones "$work/broken-zones.geojson" \
  --tariffs "$tariff" --charges "$work/x.csv" > "$work/badzones.log" 2>&1; then
  bad "solve took a broken zones file"
else
  grep -q "broken-zones.geojson" "$work/badzones.log" && ok "a broken zones file is refused, named: $(grep -m1 broken-zones "$work/badzones.log")" ||
    bad "unclear error: $(cat "$work/badzones.log")"
fi
[ "$fail" -eq 0 ] || { tail -20 "$work/serve.log"; exit 1; }
echo "e2e_charges: serve charges what solve charges, chained and verified"
