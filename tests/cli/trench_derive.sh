#!/usr/bin/env bash
# urbantoll trench derive: street sections from the London St George's OSM extract (ODbL) with its
# count line; from a JOSM file with negative ids; from the simulator's grands-boulevards scene
# (buildings.geojson + roads.geojson), compared with the scene's true sections when the simulator
# writes them (sections.geojson); wrong argument combinations refused.
# Usage: trench_derive.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "trench_derive: FAIL: $*" >&2; exit 1; }
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
nav=$data/rtklib-static-2005/brdc1820.10n

# London: every section plausible, the count line agrees with the file.
"$bin/urbantoll" trench derive --city "$osm" --out "$work/london.geojson" 2> "$work/london.log" ||
  { cat "$work/london.log" >&2; fail "derive on St George's"; }
count_line=$(grep -E "^trench derive: [0-9]+ sections on [0-9]+ of [0-9]+ segments" "$work/london.log") ||
  { cat "$work/london.log" >&2; fail "no count line"; }
echo "  $count_line"
python3 - "$work/london.geojson" "$count_line" <<'PY' || fail "St George's sections"
import json, re, statistics, sys
f = [x["properties"] for x in json.load(open(sys.argv[1]))["features"]]
n = int(re.search(r"(\d+) sections on", sys.argv[2]).group(1))
assert len(f) == n and n >= 100, (len(f), n)
assert all(5.0 <= p["W"] <= 80.0 for p in f), sorted(p["W"] for p in f)[:5]
assert all(p["origin"] == "derived" and 0.0 <= p["P_min"] <= p["P"] <= p["P_max"] <= 1.0 for p in f)
guessed = sum(p["height_guessed"] for p in f)
assert 0 < guessed < n, guessed  # 105 of the 125 buildings have no height or levels tag
both = [p["W"] for p in f if p["H_left"] > 0 and p["H_right"] > 0]
assert 10.0 <= statistics.median(both) <= 40.0, statistics.median(both)
print(f"  St George's: {n} sections, {guessed} on guessed heights, median W (both sides built) "
      f"{statistics.median(both):.1f} m")
PY

# A JOSM file (negative ids): the new street -10 gets its section, segment id "-10:0".
"$bin/urbantoll" trench derive --city "$data/osm-josm-negative-ids/josm_new_objects.osm" --out "$work/josm.geojson" \
  --quiet || fail "derive on the JOSM file"
python3 -c "
import json, sys
s = {f['properties']['segment']: f['properties'] for f in json.load(open('$work/josm.geojson'))['features']}
assert '-10:0' in s and abs(s['-10:0']['H_left'] - 10.5) < 0.5 and s['-10:0']['H_right'] == 0, s
" || fail "JOSM sections"

# The simulator's scene: its buildings and roads GeoJSON, against its true sections if written.
"$bin/urbantoll" sim --scene grands-boulevards --nav "$nav" --duration 2 --out "$work/gb" --quiet
"$bin/urbantoll" trench derive --city "$work/gb/buildings.geojson" --roads "$work/gb/roads.geojson" \
  --out "$work/gb-derived.geojson" 2> "$work/gb.log" || { cat "$work/gb.log" >&2; fail "derive on the scene"; }
python3 - "$work/gb/sections.geojson" "$work/gb-derived.geojson" <<'PY' || fail "grands-boulevards vs truth"
# Each derived section against the true section of its segment nearest to its midpoint; W where
# both are built on both sides, H per side built in both.
import json, math, os, statistics, sys
der = json.load(open(sys.argv[2]))["features"]
assert len(der) >= 40, len(der)
assert all(5.0 <= f["properties"]["W"] <= 80.0 for f in der)
if not os.path.exists(sys.argv[1]):
    print(f"  grands-boulevards: {len(der)} sections (the simulator wrote no true sections)")
    sys.exit(0)
def dist(p, c):
    k, q = math.cos(math.radians(p[1])) * 111320.0, 110540.0
    ax, ay, bx, by, px, py = c[0][0] * k, c[0][1] * q, c[-1][0] * k, c[-1][1] * q, p[0] * k, p[1] * q
    dx, dy = bx - ax, by - ay
    t = max(0.0, min(1.0, ((px - ax) * dx + (py - ay) * dy) / max(dx * dx + dy * dy, 1e-12)))
    return math.hypot(ax + t * dx - px, ay + t * dy - py)
truth = {}
for f in json.load(open(sys.argv[1]))["features"]:
    truth.setdefault(f["properties"]["segment"], []).append(f)
dw, dh = [], []
for f in der:
    p, c = f["properties"], f["geometry"]["coordinates"]
    assert p["segment"] in truth, p["segment"]
    m = ((c[0][0] + c[-1][0]) / 2, (c[0][1] + c[-1][1]) / 2)
    t = min(truth[p["segment"]], key=lambda x: dist(m, x["geometry"]["coordinates"]))["properties"]
    if min(p["H_left"], p["H_right"], t["H_left"], t["H_right"]) > 0:
        dw.append(abs(p["W"] - t["W"]))
    dh += [abs(p[s] - t[s]) for s in ("H_left", "H_right") if p[s] > 0 and t[s] > 0]
mw, mh = statistics.median(dw), statistics.median(dh)
print(f"  grands-boulevards: {len(der)} sections vs truth: |dW| median {mw:.2f} m, |dH| median {mh:.2f} m")
assert mw < 0.5 and mh < 1.0, (mw, mh)
PY

# Wrong combinations are refused with a reason.
if "$bin/urbantoll" trench derive --city "$work/gb/buildings.geojson" --out "$work/x.geojson" 2> "$work/err"; then
  fail "a buildings GeoJSON without --roads was accepted"
fi
grep -q -- "--roads" "$work/err" || fail "no reason given: $(cat "$work/err")"
if "$bin/urbantoll" trench derive --city "$osm" --roads "$osm" --out "$work/x.geojson" 2> "$work/err"; then
  fail "--roads with an OSM --city was accepted"
fi
if "$bin/urbantoll" trench derive --city "$osm" --out "$work/x.geojson" --spacing 0 2> "$work/err"; then
  fail "--spacing 0 was accepted"
fi
grep -q "spacing" "$work/err" || fail "no reason given: $(cat "$work/err")"
echo "trench_derive: ok"
