#!/usr/bin/env bash
# Side-by-side calibration of `urbantoll sim` against the real UrbanNav Hong Kong 2019 drive
# (docs/sim-calibration.md). End to end: simulates a deep-urban drive at the real drive's start
# point and time under the same navigation files, positions the real and the simulated RINEX with
# `urbantoll solve --mode spp` (all-satellite least squares) and with RTKLIB `rnx2rtkp` (single,
# L1, mask 10 deg, broadcast iono, Saastamoinen, GPS+BeiDou), and prints one markdown table: the
# real drive (485 truth epochs) next to every seed, then the spread over the seeds.
#
# The simulated drive is a fleet mixing two environments, as the real drive does (see the doc):
# DEEP_VEHICLES vehicles in the deep grid DEEP_SCENE and OPEN_VEHICLES in the open, low-rise grid
# OPEN_SCENE, every vehicle 485 s at 1 Hz; the figures pool all their truth epochs.
#
# Usage: sim_calibration.sh [BIN_DIR [DATA_DIR]]   (defaults: build/bin, tests/data of this tree)
# Environment: SEEDS ("1 2 3 4 5"), DEEP_SCENE (grid:8,8,80,30,60,35), OPEN_SCENE
# (grid:4,4,80,40,12,6), DEEP_VEHICLES (7), OPEN_VEHICLES (3), SIM_OPTS ("--cn0-zenith 42
# --cn0-horizon 26 --tracking-threshold 15"), KEEP=DIR keeps the work files there.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build/bin}
data=${2:-$here/tests/data}
seeds=${SEEDS:-1 2 3 4 5}
deep_scene=${DEEP_SCENE:-grid:8,8,80,30,60,35}
open_scene=${OPEN_SCENE:-grid:4,4,80,40,12,6}
n_deep=${DEEP_VEHICLES:-7}
n_open=${OPEN_VEHICLES:-3}
read -r -a sim_opts <<<"${SIM_OPTS:---cn0-zenith 42 --cn0-horizon 26 --tracking-threshold 15}"

command -v rnx2rtkp >/dev/null 2>&1 || {
  echo "sim_calibration: rnx2rtkp not found (Debian package rtklib)" >&2
  exit 1
}
command -v python3 >/dev/null 2>&1 || { echo "sim_calibration: python3 not found" >&2; exit 1; }
[ -x "$bin/urbantoll" ] || { echo "sim_calibration: $bin/urbantoll not built" >&2; exit 1; }

if [ -n "${KEEP:-}" ]; then
  work=$KEEP
  mkdir -p "$work"
else
  work=$(mktemp -d)
  trap 'rm -rf "$work"' EXIT
fi

hk=$data/urbannav-hk-tst-2019-drive
nav=$hk/hksc1180.19n,$hk/hksc1180.19b
# The drive's first truth point (groundTruth_TST.csv, tow 46701) and time; 485 s like the truth.
origin=22.30115538,114.17900033,6.6
start=2019-04-28T12:58:21
duration=485

cat >"$work/gc.conf" <<EOF
pos1-posmode       =single
pos1-frequency     =l1
pos1-soltype       =forward
pos1-elmask        =10
pos1-ionoopt       =brdc
pos1-tropopt       =saas
pos1-sateph        =brdc
pos1-navsys        =33
out-solformat      =llh
out-timeform       =tow
out-outstat        =off
EOF

# position OBS TRUTH_FORMAT(urbannav|csv) TRUTH LABEL: spp fixes + residuals, rnx2rtkp solution.
position() {
  "$bin/urbantoll" solve --obs "$1" --nav "$nav" --mode spp --out "$work/$4.fix.csv" \
    --residuals "$work/$4.res.csv" --quiet
  rnx2rtkp -k "$work/gc.conf" -o "$work/$4.pos" "$1" "$hk/hksc1180.19n" "$hk/hksc1180.19b" \
    >/dev/null 2>"$work/$4.rtk.err" || { tail -c 300 "$work/$4.rtk.err" >&2; exit 1; }
  printf '%s\t%s\t%s\t%s\n' "$4" "$2" "$3" "${5:-}" >>"$work/runs.tsv"
}

: >"$work/runs.tsv"
position "$hk/COM3_190428_124409.obs" urbannav "$hk/groundTruth_TST.csv" real
# Our own eval of the real drive (the reference figures of README.md) for the record.
"$bin/urbantoll" eval --fixes "$work/real.fix.csv" --truth "$hk/groundTruth_TST.csv" \
  --truth-format urbannav >"$work/real.eval.txt"

for seed in $seeds; do
  for env in deep open; do
    if [ "$env" = deep ]; then scene=$deep_scene n=$n_deep; else scene=$open_scene n=$n_open; fi
    [ "$n" -gt 0 ] || continue
    dir=$work/s$seed-$env
    "$bin/urbantoll" sim --scene "$scene" --nav "$nav" --origin "$origin" --start "$start" \
      --duration "$duration" --vehicles "$n" --rate 1 --seed "$seed" --out "$dir" --quiet \
      "${sim_opts[@]}" 2>"$dir.err" || { cat "$dir.err" >&2; exit 1; }
    for ((v = 1; v <= n; ++v)); do
      id=$(printf 'sim-%04d' "$v")
      position "$dir/$id.obs" csv "$dir/$id.truth.csv" "s$seed-$env-$id" "$seed $dir/labels.csv $id"
    done
  done
done

python3 - "$work" "$seeds" "$work/real.eval.txt" <<'PY'
import csv, math, sys, collections
work, seeds, real_eval = sys.argv[1], sys.argv[2].split(), sys.argv[3]

def pct(v, p):
    v = sorted(v)
    return v[min(len(v) - 1, int(p * (len(v) - 1) + 0.5))] if v else float('nan')

def ecef(lat, lon, h):
    a, f = 6378137.0, 1 / 298.257223563
    e2 = f * (2 - f)
    la, lo = math.radians(lat), math.radians(lon)
    n = a / math.sqrt(1 - e2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - e2) + h) * math.sin(la))

def h_err(x, t):
    lat, lon, h = t
    la, lo = math.radians(lat), math.radians(lon)
    tt = ecef(lat, lon, h)
    d = [x[i] - tt[i] for i in range(3)]
    e = -math.sin(lo) * d[0] + math.cos(lo) * d[1]
    n = -math.sin(la) * math.cos(lo) * d[0] - math.sin(la) * math.sin(lo) * d[1] + math.cos(la) * d[2]
    return math.hypot(e, n)

def truth_of(fmt, path):
    if fmt == 'urbannav':
        return {round(float(r[1])): (float(r[2]), float(r[3]), float(r[4]))
                for r in csv.reader(open(path)) if r and r[0][:1].isdigit()}
    return {round(float(r['tow'])): (float(r['lat']), float(r['lon']), float(r['h']))
            for r in csv.DictReader(open(path))}

class Acc:
    def __init__(self):
        self.truth = 0
        self.spp, self.rtk = [], []
        self.sats = collections.Counter()
        self.epochs_res = 0
        self.cn0, self.el = [], []
        self.clean = 0
        self.cls = collections.Counter()
        self.extra = []
        self.bounces = collections.Counter()
        self.env_truth = collections.Counter()  # per environment (deep / open) of the fleet
        self.env_rtk = collections.Counter()
        self.env_spp = collections.defaultdict(list)

def add_run(acc, label, fmt, truth_path, extra):
    truth = truth_of(fmt, truth_path)
    acc.truth += len(truth)
    env = label.split('-')[1] if label != 'real' else 'real'
    acc.env_truth[env] += len(truth)
    for r in csv.DictReader(open(f'{work}/{label}.fix.csv')):
        t = round(float(r['tow']))
        if t in truth and r['x']:
            acc.spp.append(h_err((float(r['x']), float(r['y']), float(r['z'])), truth[t]))
            acc.env_spp[env].append(acc.spp[-1])
    for line in open(f'{work}/{label}.pos'):
        if line.startswith('%') or not line.strip():
            continue
        f = line.split()
        t = round(float(f[1]))
        if t in truth:
            acc.rtk.append(h_err(ecef(float(f[2]), float(f[3]), float(f[4])), truth[t]))
            acc.env_rtk[env] += 1
    # Satellites with ephemeris at or above 10 deg, per epoch; C/N0, elevation, consistency.
    per_epoch = collections.defaultdict(list)
    for r in csv.DictReader(open(f'{work}/{label}.res.csv')):
        t = round(float(r['tow']))
        if t not in truth or float(r['el_deg']) < 10.0:
            continue
        per_epoch[t].append(r)
    labels = {}
    if extra:
        _, labels_path, vid = extra.split()
        for r in csv.DictReader(open(labels_path)):
            if r['vehicle'] == vid:
                labels[(round(float(r['tow'])), f"{r['sys']}{int(r['prn']):02d}")] = r
    for t, rows in per_epoch.items():
        acc.epochs_res += 1
        used = [r for r in rows if r['used'] == '1']
        for r in rows:
            acc.sats[r['sat'][0]] += 1
            acc.cn0.append(float(r['cn0']))
            acc.el.append(float(r['el_deg']))
            lab = labels.get((t, r['sat']))
            if lab:
                acc.cls[lab['class']] += 1
                if lab['class'] == 'NLOS':
                    acc.extra.append(float(lab['extra_m']))
                    acc.bounces[int(lab['reflections'])] += 1
        if used and max(abs(float(r['residual_m'])) for r in used) < 5.0:
            acc.clean += 1

real = Acc()
sims = {s: Acc() for s in seeds}
for line in open(f'{work}/runs.tsv'):
    label, fmt, truth_path, extra = line.rstrip('\n').split('\t')
    acc = real if label == 'real' else sims[extra.split()[0]]
    add_run(acc, label, fmt, truth_path, extra)

def col(a):
    n = a.epochs_res
    m = lambda v: f'{v:.1f}'
    nl = sum(a.cls.values())
    c = {
        'epochs with truth': f'{a.truth}',
        'spp availability': f'{100 * len(a.spp) / a.truth:.1f} %',
        'spp H median': f'{pct(a.spp, .5):.1f} m',
        'spp H p95': f'{pct(a.spp, .95):.1f} m',
        'rnx2rtkp availability': f'{100 * len(a.rtk) / a.truth:.1f} %',
        'rnx2rtkp H median': f'{pct(a.rtk, .5):.1f} m',
        'rnx2rtkp H p95': f'{pct(a.rtk, .95):.1f} m',
        'sats >= 10 deg per epoch, G / C': f"{m(a.sats['G'] / n)} / {m(a.sats['C'] / n)}",
        'C/N0 p10 / p50 / p90 (>= 10 deg)': f'{pct(a.cn0, .1):.0f} / {pct(a.cn0, .5):.0f} / {pct(a.cn0, .9):.0f} dB-Hz',
        'elevation p10 / p50 (tracked, >= 10 deg)': f'{pct(a.el, .1):.0f} / {pct(a.el, .5):.0f} deg',
        'epochs with every spp residual < 5 m': f'{100 * a.clean / n:.1f} %',
        'NLOS / MULTIPATH share (>= 10 deg)': (f"{100 * a.cls['NLOS'] / nl:.1f} / {100 * a.cls['MULTIPATH'] / nl:.1f} %" if nl else 'no labels'),
        'deep / open vehicles: spp H median': (' / '.join(f"{pct(a.env_spp[e], .5):.1f}" for e in ('deep', 'open')) + ' m' if 'deep' in a.env_truth else '–'),
        'deep / open vehicles: rnx2rtkp availability': (' / '.join(f"{100 * a.env_rtk[e] / a.env_truth[e]:.1f}" for e in ('deep', 'open')) + ' %' if 'deep' in a.env_truth else '–'),
        'NLOS extra path p50 / p90; > 50 m, > 100 m': (f'{pct(a.extra, .5):.0f} / {pct(a.extra, .9):.0f} m; {100 * sum(e > 50 for e in a.extra) / len(a.extra):.1f}, {100 * sum(e > 100 for e in a.extra) / len(a.extra):.1f} %' if a.extra else 'no labels'),
    }
    return c, a

cols = [col(real)] + [col(sims[s]) for s in seeds]
rows = list(cols[0][0].keys())
print('| | real drive | ' + ' | '.join(f'sim seed {s}' for s in seeds) + ' | sim spread (min–max) |')
print('|---|---|' + '---|' * len(seeds) + '---|')
def spread(key):
    # min–max over the seeds of every number of the cell ("a / b / c" cells: each part)
    parts = []
    for c, a in cols[1:]:
        nums = []
        for tok in c[key].replace(';', ' ').replace(',', ' ').split():
            try:
                nums.append(float(tok))
            except ValueError:
                pass
        parts.append(nums)
    if not parts or any(len(p) != len(parts[0]) for p in parts) or not parts[0]:
        return ''
    return ' / '.join(f'{min(p[i] for p in parts):g}–{max(p[i] for p in parts):g}'
                      for i in range(len(parts[0])))
for k in rows:
    print(f'| {k} | {cols[0][0][k]} | ' + ' | '.join(c[k] for c, _ in cols[1:]) + f' | {spread(k)} |')
# Ratios to the real drive (issue 4: spp H median and p95 within a factor 1.5).
rm, rp = pct(real.spp, .5), pct(real.spp, .95)
print()
print('spp H median / real: ' + ', '.join(f'{pct(sims[s].spp, .5) / rm:.2f}' for s in seeds) +
      '; spp H p95 / real: ' + ', '.join(f'{pct(sims[s].spp, .95) / rp:.2f}' for s in seeds))
ev = [l for l in open(real_eval) if l.startswith('horizontal error')]
print('urbantoll eval on the real drive: ' + ' '.join(ev[0].split()) if ev else '')
PY
