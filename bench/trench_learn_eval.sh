#!/usr/bin/env bash
# `urbantoll trench learn` on the simulator with the true sections hidden (docs/urban-trench.md,
# "Learned from the fleet"). Per scene: simulate LEARN + HOLDOUT vehicles; solve the LEARN vehicles
# as a server would have them (default mode, --residuals; no sections); make a naive sections file
# (the true file's lines and carriageways, W = 20 m, H = 15 m, P = 0.5, height_guessed: the true
# W/H/P are gone; the learner never sees labels.csv nor the true file); learn from the first 5, 20,
# 50, ... of them; print the median |W error|, |H error| and |P error| of the learned sections against
# the true ones per fleet size; then position the HOLDOUT vehicles (not used for learning) with
# `solve --mode spp` and no trench / the naive / the learned (largest fleet) / the true sections
# (--nlos correct) and print the median and 95th-percentile 3D errors and how often the trench's
# classes agree with the simulator's labels (LOS and MULTIPATH = direct).
#
#   bench/trench_learn_eval.sh [BIN_DIR] [DATA_DIR]
#   env: SCENES ("grands-boulevards canyon:20,25,1500"), LEARN (100), HOLDOUT (20), DURATION (600 s),
#        FLEETS ("5 20 50 100"), SEED (7), JOBS (2),
#        WORK (kept; default: a temporary directory, removed unless KEEP=1)
# bash + python3 (standard library) only.
set -euo pipefail

BIN=${1:-build/bin}
DATA=${2:-$(dirname "$0")/../tests/data}
NAV=$DATA/rtklib-static-2005/brdc1820.10n
SCENES=${SCENES:-"grands-boulevards canyon:20,25,1500"}
LEARN=${LEARN:-100}
HOLDOUT=${HOLDOUT:-20}
DURATION=${DURATION:-600}
FLEETS=${FLEETS:-"5 20 50 100"}
SEED=${SEED:-7}
JOBS=${JOBS:-2}
UT=$BIN/urbantoll
[[ -x $UT ]] || { echo "no $UT (build the urbantoll target)" >&2; exit 1; }
[[ -f $NAV ]] || { echo "no $NAV" >&2; exit 1; }
if [[ -n ${WORK:-} ]]; then
  mkdir -p "$WORK"  # given: kept
else
  WORK=$(mktemp -d)
  [[ ${KEEP:-0} == 1 ]] && echo "work directory: $WORK" || trap 'rm -rf "$WORK"' EXIT
fi

# solve_all OUT_DIR FIRST LAST SIM_DIR [solve options...]: vehicles FIRST..LAST, JOBS at a time.
solve_all() {
  local out=$1 first=$2 last=$3 sim=$4
  shift 4
  mkdir -p "$out"
  local i
  for ((i = first; i <= last; i++)); do
    local v
    v=$(printf 'sim-%04d' "$i")
    "$UT" solve --obs "$sim/$v.obs" --nav "$NAV" --systems G --quiet \
      --out "$out/$v.fixes.csv" --residuals "$out/$v.res.csv" "$@" &
    if (($(jobs -rp | wc -l) >= JOBS)); then wait -n; fi
  done
  wait
}

for scene in $SCENES; do
  name=${scene%%:*}
  D=$WORK/$name
  total=$((LEARN + HOLDOUT))
  echo "== $scene: $LEARN learning + $HOLDOUT held-out vehicles, ${DURATION} s, seed $SEED"
  t0=$(date +%s)
  "$UT" sim --scene "$scene" --nav "$NAV" --systems G --duration "$DURATION" --vehicles "$total" \
    --seed "$SEED" --out "$D/sim" --quiet
  [[ -f $D/sim/sections.geojson ]] || { echo "the simulator wrote no sections.geojson" >&2; exit 1; }
  # The naive sections: the true file's lines and carriageways, nothing of its W, H, P.
  python3 - "$D/sim/sections.geojson" "$D/naive.geojson" <<'EOF'
import json, sys
root = json.load(open(sys.argv[1]))
for f in root["features"]:
    p = f["properties"]
    keep = {k: p[k] for k in ("segment", "P_min", "P_max", "azimuth_deg", "antenna_height_m") if k in p}
    keep.update({"W": 20.0, "H": 15.0, "P": 0.5, "height_guessed": True, "origin": "manual"})
    f["properties"] = keep
json.dump(root, open(sys.argv[2], "w"))
EOF
  # What a server has of each vehicle: its fixes (the tracking filter, the default mode) and the
  # per-satellite residuals of the single-epoch least squares behind them. No sections are needed.
  solve_all "$D/learn" 1 "$LEARN" "$D/sim"
  t1=$(date +%s)
  echo "simulated and solved in $((t1 - t0)) s"
  largest=0
  for n in $FLEETS; do
    ((n <= LEARN)) || continue
    files=$(for ((i = 1; i <= n; i++)); do printf '%s/learn/sim-%04d.res.csv,' "$D" "$i"; done)
    s0=$(date +%s)
    "$UT" trench learn --sections "$D/naive.geojson" --residuals "${files%,}" --out "$D/learned-$n.geojson" \
      --fits "$D/fits-$n.csv" --quiet
    echo "learned from $n vehicles in $(($(date +%s) - s0)) s"
    largest=$n
  done
  # Holdout vehicles: no trench, naive, learned, true.
  first=$((LEARN + 1))
  solve_all "$D/pos-none" "$first" "$total" "$D/sim" --mode spp
  solve_all "$D/pos-naive" "$first" "$total" "$D/sim" --mode spp --trench "$D/naive.geojson" --nlos correct
  solve_all "$D/pos-learned" "$first" "$total" "$D/sim" --mode spp --trench "$D/learned-$largest.geojson" \
    --nlos correct
  solve_all "$D/pos-true" "$first" "$total" "$D/sim" --mode spp --trench "$D/sim/sections.geojson" --nlos correct
  python3 - "$D" "$first" "$total" "$largest" $FLEETS <<'EOF'
import csv, json, math, os, statistics, sys

d, first, last, largest = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
fleets = [int(x) for x in sys.argv[5:] if int(x) <= largest]

def sections(path):
    out = []
    for f in json.load(open(path))["features"]:
        p = f["properties"]
        h = p.get("H", 0.0)
        out.append({"W": p["W"], "Hl": p.get("H_left", h), "Hr": p.get("H_right", h), "P": p.get("P", 0.5),
                    "origin": p.get("origin", "manual"), "passes": p.get("passes", 0)})
    return out

def med(v):
    return statistics.median(v) if v else float("nan")

def pct(v, q):
    if not v:
        return float("nan")
    v = sorted(v)
    return v[min(len(v) - 1, int(round(q * (len(v) - 1))))]

truth = sections(os.path.join(d, "sim", "sections.geojson"))
naive = sections(os.path.join(d, "naive.geojson"))
print("parameter errors against the true sections (medians over the sections learned; H over both sides):")
print("  %-10s %9s %8s %10s %10s %8s %10s" % ("vehicles", "learned", "passes", "|W err| m", "|H err| m", "|P err|",
                                              "W_sigma m"))
rows = [("naive", naive, None)] + [(str(n), sections(os.path.join(d, "learned-%d.geojson" % n)), n) for n in fleets]
for label, secs, n in rows:
    idx = [i for i, s in enumerate(secs) if s["origin"] == "learned"] if n else list(range(len(secs)))
    we = [abs(secs[i]["W"] - truth[i]["W"]) for i in idx]
    he = [abs(secs[i][k] - truth[i][k]) for i in idx for k in ("Hl", "Hr")]
    pe = [abs(secs[i]["P"] - truth[i]["P"]) for i in idx]
    passes = med([secs[i]["passes"] for i in idx]) if n else 0
    ws = []
    if n:
        with open(os.path.join(d, "fits-%d.csv" % n)) as f:
            ws = [float(r["W_sigma"]) for r in csv.DictReader(f) if r["outcome"] == "learned"]
    print("  %-10s %5d/%-3d %8.0f %10.2f %10.2f %8.3f %10.2f" % (label, len(idx), len(secs), passes, med(we), med(he),
                                                               med(pe), med(ws)))

labels = {}
with open(os.path.join(d, "sim", "labels.csv")) as f:
    for r in csv.DictReader(f):
        labels[(r["vehicle"], round(float(r["tow"]) * 1000), "%s%02d" % (r["sys"], int(r["prn"])))] = r["class"]
print("positioning of the %d held-out vehicles (solve --mode spp; trench: --nlos correct):" % (last - first + 1))
print("  %-10s %8s %10s %10s %14s" % ("sections", "fixes", "3D p50 m", "3D p95 m", "class agree"))
for variant in ("none", "naive", "learned", "true"):
    errs, agree, total = [], 0, 0
    for i in range(first, last + 1):
        v = "sim-%04d" % i
        tr = {}
        with open(os.path.join(d, "sim", v + ".truth.csv")) as f:
            for r in csv.DictReader(f):
                tr[round(float(r["tow"]) * 1000)] = (float(r["x"]), float(r["y"]), float(r["z"]))
        with open(os.path.join(d, "pos-" + variant, v + ".fixes.csv")) as f:
            for r in csv.DictReader(f):
                k = round(float(r["tow"]) * 1000)
                if not r["x"] or k not in tr:
                    continue
                t = tr[k]
                errs.append(math.dist((float(r["x"]), float(r["y"]), float(r["z"])), t))
        if variant != "none":
            with open(os.path.join(d, "pos-" + variant, v + ".res.csv")) as f:
                for r in csv.DictReader(f):
                    if not r["class"]:
                        continue
                    lab = labels.get((v, round(float(r["tow"]) * 1000), r["sat"]))
                    if lab is None:
                        continue
                    total += 1
                    agree += (lab == "NLOS") == (r["class"] != "LOS")
    ca = "%.1f %%" % (100.0 * agree / total) if total else "-"
    print("  %-10s %8d %10.2f %10.2f %14s" % (variant if variant != "learned" else "learned-%d" % largest, len(errs),
                                             med(errs), pct(errs, 0.95), ca))
EOF
  echo "scene $scene done in $(($(date +%s) - t0)) s"
done
