#!/usr/bin/env bash
# urbantoll sim on an OpenStreetMap city (the London St George's extract, ODbL): segment ids
# "<osm_way_id>:<k>" in the truth, the map written back as GeoJSON, the output positioned by
# urbantoll solve. Three bounces (facade beams, docs/sim-raytrace.md).
# Usage: sim_city.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nav=$data/rtklib-static-2005/brdc1820.10n
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
fail() { echo "sim_city: FAIL: $*" >&2; exit 1; }
"$bin/urbantoll" sim --city "$osm" --nav "$nav" --duration 60 --vehicles 2 --rate 2 --seed 4 --max-bounces 3 \
  --out "$work" --quiet
python3 - "$work" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/truth.csv")))
assert len(rows) == 2 * 120, len(rows)
for r in rows:
    way, k = r["segment"].split(":")
    assert int(way) > 0 and int(k) >= 0, r["segment"]
roads = json.load(open(d + "/roads.geojson"))
ids = {f["properties"]["id"] for f in roads["features"]}
assert all(r["segment"] in ids for r in rows), "truth segment not in roads.geojson"
b = json.load(open(d + "/buildings.geojson"))
assert len(b["features"]) > 50, len(b["features"])
s = json.load(open(d + "/scenario.json"))
assert s["source"]["kind"] == "osm" and s["map"]["buildings"] == len(b["features"])
print(f"  {len(rows)} truth rows on {len(ids)} segments, {len(b['features'])} buildings")
PY
"$bin/urbantoll" solve --obs "$work/sim-0001.obs" --nav "$nav" --mode spp --out "$work/f.csv" --quiet
"$bin/urbantoll" eval --fixes "$work/f.csv" --truth "$work/sim-0001.truth.csv" --truth-format csv --json > "$work/e.json"
python3 -c "
import json, sys
e = json.load(open('$work/e.json'))
print(f\"  spp: availability {e['availability_pct']:.1f} %, H median {e['h_median_m']:.2f} m, p95 {e['h_p95_m']:.2f} m\")
sys.exit(0 if e['availability_pct'] >= 90 and e['h_median_m'] < 30 else 1)" || fail "solve/eval out of bounds"
echo "sim_city: ok"
