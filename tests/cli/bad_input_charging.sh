#!/usr/bin/env bash
# Charging input that could never charge anything is refused with a message naming the files, in
# `solve` (exit 1) and `serve` (refuses to start): a tariff zone the zones file lacks, a roads file
# with no drivable road (footways only, an empty GeoJSON), zones of another city or that no road
# enters. When only some of the priced zones miss the roads, each is a warning and the run goes on.
# Usage: bad_input_charging.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"; fastdds shm clean > /dev/null 2>&1 || true' EXIT
hk=$data/urbannav-hk-tst-2019-drive
nav=$hk/hksc1180.19n
osm=$data/osm-london-st-georges/st_georges_cycletrack.osm
ccz=$data/zones/london-ccz/london-ccz.json
lez=$data/zones/berlin-lez/berlin-lez.json
tariff=$root/deploy/examples/london-ccz-tariff.json
domain=69
pass=0
fail=0
ok() { echo "  ok   $1"; pass=$((pass + 1)); }
bad() { echo "  FAIL $1"; fail=$((fail + 1)); }

# expect_error NAME PATTERN CMD...: exit code 1 (not a crash, not 0) and stderr matching PATTERN
expect_error() {
  local name=$1 pattern=$2
  shift 2
  local rc=0
  timeout 60 "$@" > "$work/out" 2> "$work/err" || rc=$?
  if [ "$rc" -eq 1 ] && grep -Eq -- "$pattern" "$work/err"; then
    ok "$name: $(grep -E -m1 -- "$pattern" "$work/err" | head -c 400)"
  else
    bad "$name: exit $rc, stderr: $(head -c 600 "$work/err")"
  fi
}

# A few epochs of the Hong Kong drive: solve runs to its end quickly.
python3 - "$hk/COM3_190428_124409.obs" "$work/short.obs" << 'PY'
import sys
lines = open(sys.argv[1]).read().split('\n')
hdr = next(i for i, l in enumerate(lines) if 'END OF HEADER' in l)
ep = [i for i, l in enumerate(lines) if l.startswith('>')]
open(sys.argv[2], 'w').write('\n'.join(lines[:ep[5]]) + '\n')
PY
solve=("$bin/urbantoll" solve --obs "$work/short.obs" --nav "$nav" --quiet --out "$work/fixes.csv")
serve=("$bin/urbantoll" serve --domain $domain --db "$work/serve.db" --metrics-port 0 --duration 1)

# 1. A tariff zone that is not in the zones file: named with both files and the ids the file has.
python3 - "$tariff" "$work/t.json" << 'PY'
import json, sys
t = json.load(open(sys.argv[1]))
t["zones"] = {"ccz": t["zones"]["london-ccz"]}
json.dump(t, open(sys.argv[2], "w"), indent=1)
PY
python3 - "$ccz" "$work/z.geojson" << 'PY'
import json, sys
z = json.load(open(sys.argv[1]))
for f in z["features"]:
    f["properties"]["id"] = "london-ccz"
json.dump(z, open(sys.argv[2], "w"))
PY
missing="tariff $work/t.json: zone 'ccz' is not in zones file $work/z.geojson \(it defines: london-ccz\)"
expect_error "solve: tariff zone not in the zones file" "$missing" \
  "${solve[@]}" --roads "$osm" --zones "$work/z.geojson" --tariffs "$work/t.json" --charges "$work/c.csv"
[ ! -s "$work/c.csv" ] && ok "solve: no charges.csv written" || bad "solve wrote $work/c.csv"
expect_error "serve: tariff zone not in the zones file" "$missing" \
  "${serve[@]}" --roads "$osm" --zones "$work/z.geojson" --tariffs "$work/t.json"
python3 - "$work/t.json" "$work/t2.json" << 'PY'
import json, sys
t = json.load(open(sys.argv[1]))
t["zones"]["lez"] = t["zones"]["ccz"]
json.dump(t, open(sys.argv[2], "w"), indent=1)
PY
expect_error "solve: two tariff zones not in the zones file" \
  "tariff $work/t2.json: zones 'ccz', 'lez' are not in zones file $work/z.geojson \(it defines: london-ccz\)" \
  "${solve[@]}" --roads "$osm" --zones "$work/z.geojson" --tariffs "$work/t2.json" --charges "$work/c.csv"

# 2. Roads files with no drivable road.
cat > "$work/footways.osm" << 'OSM'
<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6">
  <node id="1" lat="51.5000" lon="-0.1000"/>
  <node id="2" lat="51.5000" lon="-0.0990"/>
  <node id="3" lat="51.5010" lon="-0.0990"/>
  <node id="4" lat="51.5010" lon="-0.1000"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><tag k="highway" v="footway"/></way>
  <way id="11"><nd ref="2"/><nd ref="3"/><tag k="highway" v="cycleway"/></way>
  <way id="12"><nd ref="3"/><nd ref="4"/><tag k="highway" v="steps"/></way>
  <way id="13"><nd ref="4"/><nd ref="1"/><tag k="highway" v="pedestrian"/></way>
  <way id="14"><nd ref="1"/><nd ref="3"/><tag k="highway" v="path"/></way>
  <way id="15"><nd ref="2"/><nd ref="4"/><tag k="highway" v="platform"/></way>
  <way id="16"><nd ref="1"/><nd ref="2"/><tag k="highway" v="bridleway"/></way>
  <way id="17"><nd ref="2"/><nd ref="3"/><tag k="highway" v="corridor"/></way>
  <way id="18"><nd ref="3"/><nd ref="4"/><tag k="highway" v="construction"/></way>
  <way id="19"><nd ref="4"/><nd ref="1"/><tag k="highway" v="proposed"/></way>
  <way id="20"><nd ref="1"/><nd ref="4"/><tag k="highway" v="service"/><tag k="motor_vehicle" v="no"/></way>
  <way id="30"><nd ref="1"/><nd ref="2"/><nd ref="3"/><nd ref="4"/><nd ref="1"/><tag k="building" v="yes"/></way>
</osm>
OSM
expect_error "solve: OSM roads with footways only" \
  "roads $work/footways.osm has no drivable road: of its 11 highway ways, 10 of a class not taken as a road for cars.*, 1 closed to cars" \
  "${solve[@]}" --roads "$work/footways.osm"
expect_error "serve: OSM roads with footways only" "roads $work/footways.osm has no drivable road" \
  "${serve[@]}" --roads "$work/footways.osm"
grep -v '<way id="[12][0-9]"' "$work/footways.osm" > "$work/buildings.osm"
expect_error "solve: OSM file with buildings only" \
  "roads $work/buildings.osm has no drivable road: the file has no way tagged highway" \
  "${solve[@]}" --roads "$work/buildings.osm"
printf '{"type": "FeatureCollection", "features": []}\n' > "$work/empty.geojson"
expect_error "solve: empty roads GeoJSON" "roads $work/empty.geojson has no drivable road: the file has no road feature" \
  "${solve[@]}" --roads "$work/empty.geojson"
cat > "$work/paths.geojson" << 'JSON'
{"type": "FeatureCollection", "features": [
 {"type": "Feature", "properties": {"id": "1:0", "highway": "footway"},
  "geometry": {"type": "LineString", "coordinates": [[-0.1, 51.5], [-0.099, 51.5]]}},
 {"type": "Feature", "properties": {"id": "2:0", "highway": "cycleway"},
  "geometry": {"type": "LineString", "coordinates": [[-0.099, 51.5], [-0.099, 51.501]]}}]}
JSON
expect_error "solve: roads GeoJSON of footways and cycleways" \
  "roads $work/paths.geojson has no drivable road: its 2 segments are all of classes no car drives \(highway=cycleway, footway\)" \
  "${solve[@]}" --roads "$work/paths.geojson"

# 3. Zones of another city: both files and both boxes, in degrees.
sed 's/"london-ccz"/"berlin-lez"/' "$tariff" > "$work/berlin-tariff.json"
expect_error "solve: zones of another city (Berlin LEZ on London roads)" \
  "zones file $lez meets no road of $osm: the zones the tariff .* prices \(berlin-lez\) lie in lon 13\.[0-9]+\.\.13\.[0-9]+, lat 52\.[0-9.]+, the roads in lon -0\.[0-9.]+\.\.-0\.[0-9]+, lat 51\.[0-9.]+ \(degrees\); nothing could be charged" \
  "${solve[@]}" --roads "$osm" --zones "$lez" --tariffs "$work/berlin-tariff.json" --charges "$work/c.csv"
expect_error "serve: zones of another city" "zones file $lez meets no road of $osm: .*nothing could be charged" \
  "${serve[@]}" --roads "$osm" --zones "$lez" --tariffs "$work/berlin-tariff.json"
# A zone within the roads' box that no road enters (a block 160 m from the nearest road).
printf '{"type": "Feature", "properties": {"id": "london-ccz"}, "geometry": {"type": "Polygon", "coordinates": [[[-0.1084, 51.4942], [-0.1074, 51.4942], [-0.1074, 51.4952], [-0.1084, 51.4952], [-0.1084, 51.4942]]]}}\n' \
  > "$work/block.geojson"
expect_error "solve: a zone in the roads' box that no road enters" \
  "zones file $work/block.geojson meets no road of $osm: .*\(london-ccz\) lie in lon -0\.1084\.\.-0\.1074, lat 51\.4942\.\.51\.4952, .*\(degrees\), the boxes overlap but no road segment runs inside a zone; nothing could be charged" \
  "${solve[@]}" --roads "$osm" --zones "$work/block.geojson" --tariffs "$tariff" --charges "$work/c.csv"
# Only one of two priced zones misses the roads: a warning naming it, and solve charges on.
python3 - "$ccz" "$lez" "$work/two.geojson" "$tariff" "$work/two-tariff.json" << 'PY'
import json, sys
ccz = json.load(open(sys.argv[1]))
for f in ccz["features"]:
    f["properties"]["id"] = "london-ccz"
lez = json.load(open(sys.argv[2]))
ring = [[p["longitude"], p["latitude"]] for p in lez[0]]
if ring[0] != ring[-1]:
    ring.append(ring[0])
ccz["features"].append({"type": "Feature", "properties": {"id": "berlin-lez"},
                        "geometry": {"type": "Polygon", "coordinates": [ring]}})
json.dump(ccz, open(sys.argv[3], "w"))
t = json.load(open(sys.argv[4]))
t["zones"]["berlin-lez"] = t["zones"]["london-ccz"]
json.dump(t, open(sys.argv[5], "w"), indent=1)
PY
rc=0
"${solve[@]}" --roads "$osm" --zones "$work/two.geojson" --tariffs "$work/two-tariff.json" --charges "$work/two.csv" \
  2> "$work/err" || rc=$?
warning="zones file $work/two.geojson: zone 'berlin-lez' \(lon 13\.[0-9]+\.\.13\.[0-9]+, lat 52\.[0-9.]+\) meets no road of $osm \(lon -0\.[0-9]+\.\.-0\.[0-9]+, lat 51\.[0-9.]+\): it is never charged"
if [ "$rc" -eq 0 ] && grep -Eq "warning: $warning" "$work/err" && ! grep -q "london-ccz' .*meets no road" "$work/err" &&
  [ "$(head -1 "$work/two.csv")" = "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence" ]; then
  ok "solve: one zone of two misses the roads: a warning, exit 0: $(grep -m1 'never charged' "$work/err")"
else
  bad "solve with one zone missing the roads: exit $rc, $(head -c 600 "$work/err")"
fi
rc=0
timeout 60 "${serve[@]}" --roads "$osm" --zones "$work/two.geojson" --tariffs "$work/two-tariff.json" \
  > "$work/serve.log" 2>&1 || rc=$?
if [ "$rc" -eq 0 ] && grep -Eq "warn.*$warning" "$work/serve.log"; then
  ok "serve: one zone of two misses the roads: a warning, the server runs"
else
  bad "serve with one zone missing the roads: exit $rc, $(head -c 600 "$work/serve.log")"
fi

echo "bad_input_charging: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
