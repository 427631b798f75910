#!/usr/bin/env bash
# `urbantoll trench learn` end to end: a simulated canyon, its vehicles solved with --residuals, the
# true sections hidden behind a naive file (W 30, H 10, guessed): the learned file is a sections file
# the solver reads, marked learned with its passes, and closer to the truth than the naive one; bad
# input is refused. Usage: trench_learn.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
nav=$data/rtklib-static-2005/brdc1820.10n
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$bin/urbantoll" sim --scene canyon:20,25,1000 --nav "$nav" --systems G --duration 300 --vehicles 8 --seed 3 \
  --out "$work/sim" --quiet
mkdir -p "$work/fleet"
for obs in "$work"/sim/sim-*.obs; do
  v=$(basename "$obs" .obs)
  "$bin/urbantoll" solve --quiet --obs "$obs" --nav "$nav" --systems G --out "$work/fleet/$v.fixes.csv" \
    --residuals "$work/fleet/$v.res.csv"
done
python3 - "$work/sim/sections.geojson" "$work/naive.geojson" << 'PY'
import json, sys
j = json.load(open(sys.argv[1]))
for f in j["features"]:
    p = f["properties"]
    p.update({"W": 30.0, "H_left": 10.0, "H_right": 10.0, "height_guessed": True, "origin": "manual"})
json.dump(j, open(sys.argv[2], "w"))
PY
"$bin/urbantoll" trench learn --sections "$work/naive.geojson" --residuals "$work/fleet" \
  --out "$work/learned.geojson" 2> "$work/learn.log" || { cat "$work/learn.log"; exit 1; }
python3 - "$work/sim/sections.geojson" "$work/naive.geojson" "$work/learned.geojson" << 'PY' &&
import json, statistics, sys
true, naive, learned = ([f["properties"] for f in json.load(open(p))["features"]] for p in sys.argv[1:4])
learnt = [l for l in learned if l.get("origin") == "learned"]
assert len(learnt) >= len(learned) // 2, f"{len(learnt)} of {len(learned)} sections learned"
assert all(l.get("passes", 0) > 0 for l in learnt)
def err(a, key):  # over the sections the learner learned
    return statistics.median(abs(x[key] - t[key]) for x, t, l in zip(a, true, learned) if l.get("origin") == "learned")
for key in ("W", "H_left"):
    e_naive, e_learned = err(naive, key), err(learned, key)
    assert e_learned < e_naive, f"{key}: learned off by {e_learned:.2f} m, naive by {e_naive:.2f} m"
    print(f"  {key}: median error naive {e_naive:.2f} m, learned {e_learned:.2f} m")
PY
  ok "learned sections closer to the truth than the naive ones" || bad "learned sections not better"
"$bin/urbantoll" solve --quiet --obs "$work/sim/sim-0001.obs" --nav "$nav" --trench "$work/learned.geojson" \
  --out "$work/x.csv" && ok "solve reads the learned file" || bad "solve refuses the learned file"
if "$bin/urbantoll" trench learn --sections "$work/naive.geojson" --residuals "$work/nothing" \
  --out "$work/y.geojson" 2> "$work/err"; then
  bad "learn accepted a missing residuals directory"
else
  ok "missing input refused: $(head -1 "$work/err")"
fi
[ "$fail" -eq 0 ]
echo "trench_learn: learned sections from the fleet"
