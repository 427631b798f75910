#!/usr/bin/env bash
# RTKLIB's rnx2rtkp reads urbantoll sim's RINEX 3.03 and positions it: single mode on a lightly
# built street, fixes for most epochs (>= 60 %), within tens of metres of the truth at most.
# Usage: sim_rtklib.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nav=$data/rtklib-static-2005/brdc1820.10n
fail() { echo "sim_rtklib: FAIL: $*" >&2; exit 1; }
command -v rnx2rtkp >/dev/null 2>&1 || fail "rnx2rtkp not found on PATH (Debian package rtklib; deploy/install-deps.sh installs it)"
"$bin/urbantoll" sim --scene canyon:40,12,300 --nav "$nav" --duration 120 --vehicles 1 --seed 5 --out "$work" --quiet
rnx2rtkp -p 0 -m 10 -sys G -o "$work/rtk.pos" "$work/sim-0001.obs" "$nav" 2> "$work/rtk.err" || fail "rnx2rtkp failed: $(tail -c 300 "$work/rtk.err")"
python3 - "$work/rtk.pos" "$work/sim-0001.truth.csv" <<'PY' || exit 1
import csv, math, sys
def ecef(lat, lon, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo), (n * (1 - e2) + h) * math.sin(la))
truth = {}
for r in csv.DictReader(open(sys.argv[2])):
    truth[round(float(r["tow"]), 1)] = (float(r["x"]), float(r["y"]), float(r["z"]), math.radians(float(r["lat"])), math.radians(float(r["lon"])))
errs = []
for line in open(sys.argv[1]):
    if line.startswith("%") or not line.strip():
        continue
    f = line.split()
    tow = round(float(f[1]), 1)
    if tow not in truth:
        continue
    x, y, z = ecef(float(f[2]), float(f[3]), float(f[4]))
    tx, ty, tz, la, lo = truth[tow]
    dx, dy, dz = x - tx, y - ty, z - tz
    e = -math.sin(lo) * dx + math.cos(lo) * dy
    n = -math.sin(la) * math.cos(lo) * dx - math.sin(la) * math.sin(lo) * dy + math.cos(la) * dz
    errs.append(math.hypot(e, n))
errs.sort()
avail = 100.0 * len(errs) / len(truth)
med = errs[len(errs) // 2] if errs else float("nan")
print(f"  rnx2rtkp single: {len(errs)}/{len(truth)} epochs ({avail:.1f} %), H median {med:.2f} m")
if avail < 60 or not med < 30:
    print("sim_rtklib: FAIL: availability or error out of bounds", file=sys.stderr)
    sys.exit(1)
PY
echo "sim_rtklib: ok"
