#!/usr/bin/env bash
# urbantoll roads match: the two map-matching baselines end to end. The simulator drives two
# vehicles through the London St George's OSM extract, `solve` makes fixes without the map, and
# both methods match them onto the roads; the share of epochs on the true segment (truth.csv's
# `segment`) is printed for each, the HMM must do at least as well as the nearest segment and
# clear a measured floor. A malformed fixes file is refused with its line; a foreign CSV too.
# Usage: roads_match.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "roads_match: FAIL: $*" >&2; exit 1; }
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
nav=$data/rtklib-static-2005/brdc1820.10n

"$bin/urbantoll" sim --city "$osm" --nav "$nav" --systems G --duration 120 --vehicles 2 --seed 3 \
  --out "$work/sim" --quiet || fail "sim"
"$bin/urbantoll" solve --obs "$work/sim/sim-0001.obs" --nav "$nav" --systems G --out "$work/fixes.csv" \
  --quiet || fail "solve"
for method in nearest hmm; do
  "$bin/urbantoll" roads match --roads "$osm" --fixes "$work/fixes.csv" --method "$method" \
    --out "$work/$method.csv" 2> "$work/$method.log" || { cat "$work/$method.log" >&2; fail "match $method"; }
  grep -E "^roads match: $method: [0-9]+ epochs, [0-9]+ fixes, [0-9]+ matched, [0-9]+ breaks, [0-9]+ fixes/s" \
    "$work/$method.log" > /dev/null || { cat "$work/$method.log" >&2; fail "no summary line ($method)"; }
done
python3 - "$work/sim/sim-0001.truth.csv" "$work/fixes.csv" "$work/nearest.csv" "$work/hmm.csv" <<'PY' ||
import csv, sys
truth = {round(float(r["tow"]), 3): r["segment"] for r in csv.DictReader(open(sys.argv[1]))}
fixes = list(csv.DictReader(open(sys.argv[2])))
share = {}
for name, path in (("nearest", sys.argv[3]), ("hmm", sys.argv[4])):
    rows = list(csv.DictReader(open(path)))
    assert list(rows[0].keys()) == "week,tow,segment,along_m,lateral_m,x,y,z".split(","), rows[0].keys()
    assert len(rows) == len(fixes), (name, len(rows), len(fixes))
    for r, f in zip(rows, fixes):
        assert (r["week"], r["tow"]) == (f["week"], f["tow"]), (name, r, f)
        assert r["segment"] == "" or f["x"] != "", (name, r)  # no match without a fix
    right = sum(1 for r in rows if r["segment"] and truth.get(round(float(r["tow"]), 3)) == r["segment"])
    share[name] = right / len(rows)
    print("  %-7s true segment on %d of %d epochs (%.1f %%)" % (name, right, len(rows), 100 * share[name]))
assert share["hmm"] >= share["nearest"], share
assert share["hmm"] >= 0.85, share  # measured 0.958 (nearest 0.850)
PY
  fail "route correctness"

# Malformed input: a bad number names its line; a CSV without the columns is refused; no crash.
head -5 "$work/fixes.csv" > "$work/bad.csv"
sed -n 6p "$work/fixes.csv" | awk -F, 'BEGIN{OFS=","} {$3="12x4"; print}' >> "$work/bad.csv"
if "$bin/urbantoll" roads match --roads "$osm" --fixes "$work/bad.csv" --out "$work/bad.out" 2> "$work/bad.log"; then
  fail "a malformed fixes file was accepted"
fi
grep -q "bad.csv:6:" "$work/bad.log" || { cat "$work/bad.log" >&2; fail "the error does not name line 6"; }
echo "  malformed: $(cat "$work/bad.log")"
printf 'a,b,c\n1,2,3\n' > "$work/foreign.csv"
if "$bin/urbantoll" roads match --roads "$osm" --fixes "$work/foreign.csv" --out "$work/f.out" 2> "$work/f.log"; then
  fail "a CSV without week,tow,x,y,z was accepted"
fi
grep -q "foreign.csv:1: not a fixes CSV: no column week, tow, x, y, z" "$work/f.log" ||
  { cat "$work/f.log" >&2; fail "unclear error for a foreign CSV"; }
"$bin/urbantoll" roads match --roads "$osm" --fixes "$work/fixes.csv" --method viterbi --out "$work/v.out" \
  2> /dev/null && fail "an unknown method was accepted"
echo "roads_match: ok"
