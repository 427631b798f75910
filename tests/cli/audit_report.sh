#!/usr/bin/env bash
# urbantoll audit report in a real browser: a known trip (lib_audit.sh.inc) in a SQLite store, its
# HTML report with the street map and the zone, rendered by headless Chromium. The DOM after the
# page's scripts ran must hold the zone boundary, the matched path and one circle per fix of the
# trip, no script error and only the page's own scripts (a vehicle id "<script>..." stays text);
# the screenshot must show the path's and the zone's colours. Then the CLI's charges CSV, verify
# (intact, then tampered: exit 3 naming the record) and a missing database.
# Usage: audit_report.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
work=$(mktemp -d)
trap '[ -n "${AUDIT_KEEP:-}" ] && cp -r "$work" "$AUDIT_KEEP"; rm -rf "$work"' EXIT
fail() { echo "audit_report: FAIL: $*" >&2; exit 1; }
# shellcheck source=lib_audit.sh.inc
source "$(dirname "$0")/lib_audit.sh.inc"
make_audit_db "$work/audit.db" "$work/street.osm" "$work/zones.geojson"

"$bin/urbantoll" audit report --db "$work/audit.db" --vehicle car-1 --trip "$audit_trip" --out "$work/trip.html" \
  --roads "$work/street.osm" --zones "$work/zones.geojson" 2> "$work/report.log" || { cat "$work/report.log" >&2; fail "report"; }
grep -q "audit report: 2 charges, 25 fixes; wrote" "$work/report.log" || { cat "$work/report.log" >&2; fail "summary"; }
"$bin/urbantoll" audit report --db "$work/audit.db" --vehicle "$audit_hostile" --trip "$audit_trip" \
  --out "$work/hostile.html" 2> "$work/hostile.log" || { cat "$work/hostile.log" >&2; fail "hostile report"; }

chrome() {
  HOME=$work timeout 120 /usr/bin/chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
    --user-data-dir="$(mktemp -d -p "$work")" --window-size=1200,900 "$@"
}
for page in trip hostile; do
  chrome --dump-dom "file://$work/$page.html" > "$work/$page.dom" 2> "$work/$page.chrome.log" ||
    { tail -20 "$work/$page.chrome.log" >&2; fail "chromium --dump-dom $page"; }
done
chrome --screenshot="$work/trip.png" "file://$work/trip.html" 2> "$work/shot.log" ||
  { tail -20 "$work/shot.log" >&2; fail "chromium --screenshot"; }

python3 - "$work" <<'PY' || fail "report checks"
import re, struct, sys, zlib
work = sys.argv[1]

def root_attrs(dom):
    html = re.search(r"<html([^>]*)>", dom).group(1)
    return dict(re.findall(r'([\w-]+)="([^"]*)"', html))

dom = open(f"{work}/trip.dom").read()
a = root_attrs(dom)
assert a.get("data-ready") == "1", ("the page's scripts did not run", a)
assert "data-errors" not in a, ("script errors", a.get("data-errors"))
assert a.get("data-fix-circles") == "25", a  # fixes 5..29 of car-1: the trip's charged span
assert a.get("data-scripts") == "2", a
assert len(re.findall(r'<circle class="fix ', dom)) == 25
assert len(re.findall(r'<circle class="fix ev-good"', dom)) == 15
assert re.search(r'<g id="zone-boundary">\s*<path class="zone" data-zone="ccz"', dom), "no zone boundary"
pieces = re.findall(r'<polyline class="path-piece" data-segment="(100:[01])"', dom)
assert pieces == ["100:0", "100:1", "100:1"], pieces
assert len(re.findall(r'<line class="road"', dom)) == 4, "roads: 3 segments of way 100, 1 of way 200"
assert len(re.findall(r'<circle class="crossing', dom)) == 2
assert len(re.findall(r'<tr class="charge">', dom)) == 2
assert re.search(r'id="chain-verdict" class="intact">intact: 2 records verified', dom), "chain verdict"
print("  DOM: 25 fix circles, 3 path pieces, 4 roads, zone, 2 crossings, 2 charges, chain intact, no errors")

hostile = open(f"{work}/hostile.dom").read()
h = root_attrs(hostile)
assert h.get("data-ready") == "1" and "data-errors" not in h, h
assert h.get("data-scripts") == "2", ("an injected script element", h)
assert "&lt;script&gt;alert(1)&lt;/script&gt;" in hostile
print("  hostile id: shown as text, 2 scripts (the page's own)")

# The screenshot: decode the PNG (8-bit RGB/RGBA, non-interlaced) and count the path's and zone's colours.
data = open(f"{work}/trip.png", "rb").read()
assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20000, len(data)
pos, idat, ihdr = 8, b"", None
while pos < len(data):
    n, kind = struct.unpack(">I4s", data[pos:pos + 8])
    body = data[pos + 8:pos + 8 + n]
    if kind == b"IHDR": ihdr = struct.unpack(">IIBBBBB", body)
    if kind == b"IDAT": idat += body
    pos += 12 + n
w, hgt, depth, ctype, _, _, interlace = ihdr
assert depth == 8 and ctype in (2, 6) and interlace == 0, ihdr
bpp = 3 if ctype == 2 else 4
raw, stride = zlib.decompress(idat), w * bpp
prev, rows, i = bytearray(stride), [], 0
for _ in range(hgt):
    f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
    for x in range(stride):
        left = line[x - bpp] if x >= bpp else 0
        up, ul = prev[x], prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + left) & 255
        elif f == 2: line[x] = (line[x] + up) & 255
        elif f == 3: line[x] = (line[x] + (left + up) // 2) & 255
        elif f == 4:
            p = left + up - ul; pa, pb, pc = abs(p - left), abs(p - up), abs(p - ul)
            line[x] = (line[x] + (left if pa <= pb and pa <= pc else up if pb <= pc else ul)) & 255
    rows.append(line); prev = line
def count(rgb, tol=6):
    return sum(1 for r in rows for x in range(0, stride, bpp)
               if all(abs(r[x + k] - rgb[k]) <= tol for k in range(3)))
path_px, zone_px = count((0xe0, 0x00, 0x7a)), count((0x00, 0x50, 0xff))
print(f"  screenshot {w}x{hgt}: {path_px} path pixels, {zone_px} zone-boundary pixels")
assert path_px > 500, path_px  # ~170 m of 5 px wide line at ~3 px/m
assert zone_px > 2000, zone_px  # a ~580 x 360 px rectangle outlined 4 px wide
PY

# charges.csv columns; verify intact, then a tampered amount: exit 3 naming the record.
"$bin/urbantoll" audit charges --db "$work/audit.db" --vehicle car-1 --format csv > "$work/charges.csv"
[ "$(head -1 "$work/charges.csv")" = "vehicle,zone,trip,start,end,distance_m,amount_minor,currency,evidence" ] ||
  fail "csv header: $(head -1 "$work/charges.csv")"
[ "$(sed -n 2p "$work/charges.csv")" = \
  "car-1,ccz,2026-03-02T08:15:00Z,2026-03-02T08:15:05.000Z,2026-03-02T08:15:19.000Z,100.000,150,GBP,good" ] ||
  fail "csv row: $(sed -n 2p "$work/charges.csv")"
"$bin/urbantoll" audit verify --db "$work/audit.db" > "$work/verify.out" || fail "verify of an intact store: $(cat "$work/verify.out")"
grep -q "audit verify: 2 chains, all intact" "$work/verify.out" || fail "verify output: $(cat "$work/verify.out")"
python3 -c "import sqlite3,sys; d=sqlite3.connect(sys.argv[1]); d.execute(\"UPDATE charges SET amount_minor=5 WHERE chain_index=2 AND vehicle='car-1'\"); d.commit()" "$work/audit.db"
set +e
"$bin/urbantoll" audit verify --db "$work/audit.db" --vehicle car-1 > "$work/tampered.out"
rc=$?
set -e
[ $rc -eq 3 ] || fail "verify of a tampered store exited $rc: $(cat "$work/tampered.out")"
grep -q "car-1: BROKEN at index 2: hash mismatch" "$work/tampered.out" || fail "tampered output: $(cat "$work/tampered.out")"
echo "  verify: intact, then tampered -> exit 3: $(head -1 "$work/tampered.out")"

if "$bin/urbantoll" audit charges --db "$work/none.db" 2> "$work/missing.log"; then fail "a missing db was accepted"; fi
grep -q "none.db: no such database file" "$work/missing.log" || fail "missing db: $(cat "$work/missing.log")"
[ ! -e "$work/none.db" ] || fail "the audit created a database"
echo "audit_report: OK"
