#!/usr/bin/env bash
# urbantoll solve + eval on simulator output: noise-free, atmosphere-free open street -> the truth
# to the centimetre; the full model in a canyon -> fixes almost every epoch with canyon-sized
# errors. Usage: sim_solve_eval.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nav=$data/rtklib-static-2005/brdc1820.10n
fail() { echo "sim_solve_eval: FAIL: $*" >&2; exit 1; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])" "$1" "$2"; }
# (1) A 200 m wide, 1 m high "canyon": open sky. No noise, atmosphere or multipath.
"$bin/urbantoll" sim --scene canyon:200,1,300 --nav "$nav" --duration 60 --vehicles 2 --seed 3 --out "$work/clean" \
  --no-noise --no-atmosphere --no-multipath --quiet
for v in sim-0001 sim-0002; do
  "$bin/urbantoll" solve --obs "$work/clean/$v.obs" --nav "$nav" --mode spp --iono none --tropo none --out "$work/clean/$v.fix.csv" --quiet
  "$bin/urbantoll" eval --fixes "$work/clean/$v.fix.csv" --truth "$work/clean/$v.truth.csv" --truth-format csv --json > "$work/clean/$v.json"
  avail=$(field "$work/clean/$v.json" availability_pct)
  hmax=$(field "$work/clean/$v.json" h_max_m)
  vmax=$(field "$work/clean/$v.json" v_max_m)
  python3 -c "import sys; sys.exit(0 if float('$avail') == 100 and float('$hmax') < 0.02 and float('$vmax') < 0.02 else 1)" ||
    fail "clean $v: availability $avail %, H max $hmax m, V max $vmax m (expected 100 %, < 0.02 m)"
  echo "  clean $v: availability $avail %, H max $hmax m, V max $vmax m"
done
# (2) The full model in a 20 m x 30 m canyon, default solver mode.
"$bin/urbantoll" sim --scene canyon:20,30,300 --nav "$nav" --duration 120 --vehicles 1 --seed 3 --out "$work/canyon" --quiet
"$bin/urbantoll" solve --obs "$work/canyon/sim-0001.obs" --nav "$nav" --mode spp --out "$work/canyon/fix.csv" --quiet
"$bin/urbantoll" eval --fixes "$work/canyon/fix.csv" --truth "$work/canyon/sim-0001.truth.csv" --truth-format csv --json > "$work/canyon/e.json"
avail=$(field "$work/canyon/e.json" availability_pct)
hmed=$(field "$work/canyon/e.json" h_median_m)
hp95=$(field "$work/canyon/e.json" h_p95_m)
python3 -c "import sys; sys.exit(0 if float('$avail') >= 90 and 1.0 < float('$hmed') < 60 and float('$hp95') < 300 else 1)" ||
  fail "canyon: availability $avail %, H median $hmed m, p95 $hp95 m"
echo "  canyon spp: availability $avail %, H median $hmed m, p95 $hp95 m"
# The combined truth.csv works too for a single vehicle.
"$bin/urbantoll" eval --fixes "$work/canyon/fix.csv" --truth "$work/canyon/truth.csv" --truth-format csv --json > /dev/null ||
  fail "eval does not take truth.csv"
echo "sim_solve_eval: ok"
