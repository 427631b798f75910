#!/usr/bin/env bash
# The Urban Trench end to end: on a simulated canyon with its true sections, `urbantoll solve
# --trench` corrects NLOS ranges (fixes and residual files carry the trench columns, the error drops
# against the same solve without the trench), and `urbantoll serve --trench` + `replay` over DDS
# give the same fixes as the offline solve. Usage: e2e_trench.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
nav=$data/rtklib-static-2005/brdc1820.10n
domain=57
server_test_scratch  # $work, $server_pid, $port; cleaned up on exit

"$bin/urbantoll" sim --scene canyon:20,30,1200 --nav "$nav" --systems G --duration 120 --seed 11 \
  --out "$work/sim" --quiet
[ -s "$work/sim/sections.geojson" ] && ok "the simulator wrote its true sections" || bad "no sections.geojson"
obs=$work/sim/sim-0001.obs
truth=$work/sim/sim-0001.truth.csv
"$bin/urbantoll" solve --quiet --obs "$obs" --nav "$nav" --out "$work/plain.csv"
"$bin/urbantoll" solve --quiet --obs "$obs" --nav "$nav" --trench "$work/sim/sections.geojson" \
  --out "$work/trench.csv" --residuals "$work/res.csv"

# The trench columns are filled, and the residual rows carry the class.
python3 - "$work/trench.csv" "$work/res.csv" << 'PY' && ok "fixes carry nlos/corr_m, residuals class/reflections/extra_m" || bad "trench columns missing"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
with_nlos = [r for r in rows if r["nlos"] not in ("", "0")]
assert len(with_nlos) > len(rows) // 2, f"{len(with_nlos)} of {len(rows)} fixes saw NLOS satellites"
assert all(float(r["corr_m"]) >= 0 for r in rows if r["corr_m"])
res = list(csv.DictReader(open(sys.argv[2])))
classes = {r["class"] for r in res}
assert {"LOS", "NLOS"} <= classes, classes
assert all(float(r["extra_m"]) > 0 for r in res if r["class"] == "NLOS")
PY
median() { "$bin/urbantoll" eval --fixes "$1" --truth "$truth" --truth-format csv --json |
  python3 -c "import json,sys; print(json.load(sys.stdin)[\"h_median_m\"])"; }
m0=$(median "$work/plain.csv")
m1=$(median "$work/trench.csv")
python3 -c "import sys; sys.exit(0 if $m1 < 0.8 * $m0 else 1)" && ok "trench: horizontal median $m1 m, without $m0 m" ||
  bad "trench does not help: horizontal median $m1 m, without $m0 m"

# Over DDS: serve with the same sections gives the same fixes.
"$bin/urbantoll" serve --domain $domain --db "$work/db" --metrics-port "$port" --duration 120 \
  --trench "$work/sim/sections.geojson" > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 50); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done
timeout 60 "$bin/urbantoll" replay --domain $domain --settle 2 --source "$obs" --nav "$nav" \
  --out "$work/replay.csv" --wait-fixes 20 > "$work/replay.out" 2> "$work/replay.err" ||
  { cat "$work/replay.err"; exit 1; }
if same_fixes "$work/trench.csv" "$work/replay.csv"; then ok "serve --trench fixes identical to solve --trench (1e-3 m)"; else bad "serve --trench fixes differ"; fi
metrics=$(curl -sf "http://127.0.0.1:$port/metrics")
applied=$(awk '$1 == "urbantoll_trench_epochs_total{state=\"applied\"}" {print $2}' <<< "$metrics")
[ "${applied:-0}" -gt 0 ] && ok "/metrics: $applied epochs through the trench" || bad "/metrics: no trench epochs"
grep -q "Urban Trench" "$work/serve.log" && ok "serve logs the sections it loaded" || bad "no trench line in the log"
stop_bounded "$server_pid" || bad "server did not stop cleanly"
server_pid=""

# A broken sections file is refused with its reason, by solve and by serve.
echo '{"type":"FeatureCollection","features":[{"type":"Feature","geometry":{"type":"LineString","coordinates":[[2.3,48.8],[2.31,48.8]]},"properties":{"segment":"a:0","H":10}}]}' > "$work/bad.geojson"
if "$bin/urbantoll" solve --quiet --obs "$obs" --nav "$nav" --trench "$work/bad.geojson" --out "$work/x.csv" 2> "$work/err"; then
  bad "solve accepted a section without W"
else
  grep -q "W" "$work/err" && ok "solve refuses a section without W: $(head -1 "$work/err")" || bad "unclear error: $(cat "$work/err")"
fi
[ "$fail" -eq 0 ] || { echo "server log:"; tail -20 "$work/serve.log"; exit 1; }
echo "e2e_trench: the trench corrects, and serves the same fixes as solve"
