#!/usr/bin/env bash
# urbantoll sim is deterministic: the canyon scene run twice with the same seed gives identical
# bytes in every output file; another seed gives other observations. Usage: sim_determinism.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nav=$data/rtklib-static-2005/brdc1820.10n
run() { "$bin/urbantoll" sim --scene canyon:20,30,300 --nav "$nav" --duration 60 --vehicles 3 --rate 2 --seed "$1" --out "$2" --quiet; }
run 7 "$work/a"
run 7 "$work/b"
run 8 "$work/c"
n=0
for f in "$work"/a/*; do
  name=$(basename "$f")
  cmp "$f" "$work/b/$name" || { echo "sim_determinism: FAIL: $name differs between two runs with seed 7" >&2; exit 1; }
  n=$((n + 1))
done
[ "$n" -ge 10 ] || { echo "sim_determinism: FAIL: only $n output files" >&2; exit 1; }
for f in sim-0001.obs truth.csv labels.csv route.csv; do
  if cmp -s "$work/a/$f" "$work/c/$f"; then
    echo "sim_determinism: FAIL: $f identical for seeds 7 and 8" >&2
    exit 1
  fi
done
# The expected files are there and non-trivial.
for f in sim-0001.obs sim-0002.obs sim-0003.obs truth.csv route.csv sim-0001.route.csv labels.csv scenario.json roads.geojson buildings.geojson; do
  [ -s "$work/a/$f" ] || { echo "sim_determinism: FAIL: $f missing or empty" >&2; exit 1; }
done
rows=$(($(wc -l < "$work/a/truth.csv") - 1))
[ "$rows" -eq 360 ] || { echo "sim_determinism: FAIL: truth.csv has $rows rows, expected 3 x 120" >&2; exit 1; }
grep -q '"seed": 7' "$work/a/scenario.json" || { echo "sim_determinism: FAIL: seed not in scenario.json" >&2; exit 1; }
echo "sim_determinism: ok ($n files identical for one seed; another seed differs)"
