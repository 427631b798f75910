#!/usr/bin/env python3
"""Urban Trench evaluation (docs/results/urban-trench.md): the paper's Table 3 layout per scene,
CDFs of the 3D error (SVG), the closed form's confusion matrix against the simulator's tracer, and
the sensitivity to errors in W, H, P and the street azimuth.

Usage: bench/urban_trench_eval.py BIN_DIR DATA_DIR OUT_DIR [--seeds 1,2,3] [--starts 0,7200]
       [--vehicles 4] [--duration 600] [--scenes nantes,paris-xii,grands-boulevards,toulouse]
       [--sections true|DIR] [--quick]
Everything is simulated here (python3 standard library only); nothing is read from elsewhere.
"""
import argparse
import csv
import json
import math
import os
import statistics
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

NAV = "rtklib-static-2005/brdc1820.10n"
START0 = "2010-07-01T00:00:00"  # brdc1820.10n: GPS, 2010-07-01 (the paper's era of GPS-only receivers)

# (name, estimator, trench policy, extra solve flags)
SOLVERS = [
    ("all-SV", "spp", None, []),
    ("LOS-only", "spp", "exclude", []),
    ("mixed (paper)", "spp", "correct", ["--trench-fill", "until-solvable"]),
    ("mixed (all, weighted)", "spp", "correct", []),
    ("mixed + P hypotheses", "spp", "correct", ["--trench-hypotheses", "5"]),
    ("raim", "raim", None, []),
    ("raim + mixed", "raim", "correct", []),
    ("robust", "robust", None, []),
    ("robust + mixed", "robust", "correct", []),
    ("track", "track", None, []),
    ("track + LOS-only", "track", "exclude", []),
    ("track + mixed", "track", "correct", []),
    ("track + mixed + P hypotheses", "track", "correct", ["--trench-hypotheses", "5"]),
]


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r.stdout


def start_iso(offset_s):
    h, rem = divmod(int(offset_s), 3600)
    m, s = divmod(rem, 60)
    return f"2010-07-01T{h:02d}:{m:02d}:{s:02d}"


def scene_args(scene):
    """`osm:FILE` is an OpenStreetMap city (sections derived from its buildings), else a scene."""
    return ["--city", scene[4:]] if scene.startswith("osm:") else ["--scene", scene]


def scene_tag(scene):
    return os.path.basename(scene[4:]).split(".")[0] if scene.startswith("osm:") else scene.replace(":", "_")


def derived_sections(a, scene, d):
    out = os.path.join(d, "derived.geojson")
    if not os.path.exists(out):
        run([f"{a.bin}/urbantoll", "trench", "derive", "--city", scene[4:], "--out", out])
    return out


def simulate(a, scene, seed, start, out):
    if not os.path.exists(os.path.join(out, "scenario.json")):
        run([f"{a.bin}/urbantoll", "sim"] + scene_args(scene) + ["--nav", a.nav, "--systems", "G",
             "--start", start_iso(start), "--duration", str(a.duration), "--vehicles", str(a.vehicles),
             "--seed", str(seed), "--out", out, "--quiet"])
    return sorted(f[:-4] for f in os.listdir(out) if f.endswith(".obs"))


def read_truth(path):
    t = {}
    for r in csv.DictReader(open(path)):
        t[round(float(r["tow"]), 3)] = (float(r["x"]), float(r["y"]), float(r["z"]), float(r["lat"]),
                                        float(r["lon"]))
    return t


def horizontal_error(r, t):
    lat, lon = math.radians(t[3]), math.radians(t[4])
    d = [float(r[c]) - t[i] for i, c in enumerate("xyz")]
    e = -math.sin(lon) * d[0] + math.cos(lon) * d[1]
    n = -math.sin(lat) * math.cos(lon) * d[0] - math.sin(lat) * math.sin(lon) * d[1] + math.cos(lat) * d[2]
    return math.hypot(e, n)


def errors_3d(fixes_csv, truth, pl=None):
    """Per truth epoch: the 3D error of its fix, or None; and the satellites used. `pl` (a list)
    receives, per integrity-checked fix with a trench protection level, whether H error > TPL."""
    out, nsat = [], []
    rows = {round(float(r["tow"]), 3): r for r in csv.DictReader(open(fixes_csv)) if r["tow"]}
    for tow, (x, y, z, _, _) in truth.items():
        r = rows.get(tow)
        if not r or not r["x"]:
            out.append(None)
            continue
        out.append(math.dist((float(r["x"]), float(r["y"]), float(r["z"])), (x, y, z)))
        nsat.append(int(r["nsat"]))
        if pl is not None and r.get("tpl_h") and r["status"] in ("valid", "excluded"):
            pl.append(horizontal_error(r, truth[tow]) > float(r["tpl_h"]))
    return out, nsat


def solve(a, obs, sections, solver, out_csv, residuals=None):
    name, mode, policy, extra = solver
    cmd = [f"{a.bin}/urbantoll", "solve", "--quiet", "--obs", obs, "--nav", a.nav, "--systems", "G",
           "--mode", mode, "--out", out_csv] + extra
    if policy:
        cmd += ["--trench", sections, "--nlos", policy]
    if residuals:
        cmd += ["--residuals", residuals]
    run(cmd)


def table_row(name, errs, nsat, base_median):
    fixes = [e for e in errs if e is not None]
    avail = 100.0 * len(fixes) / max(1, len(errs))
    med = statistics.median(fixes) if fixes else float("nan")
    gain = 100.0 * (1 - med / base_median) if base_median and fixes else float("nan")
    return {"solver": name, "epochs": len(errs), "availability": avail,
            "satellites": statistics.mean(nsat) if nsat else 0.0, "median": med, "gain": gain,
            "p95": sorted(fixes)[int(0.95 * (len(fixes) - 1))] if fixes else float("nan")}


def evaluate_scene(a, scene, solvers, sections_of=None, tag=""):
    """Pools every seed, start and vehicle of a scene; returns rows and the raw errors."""
    jobs = []
    for seed in a.seeds:
        for start in a.starts:
            d = os.path.join(a.out, f"{scene_tag(scene)}-s{seed}-t{start}")
            vehicles = simulate(a, scene, seed, start, d)
            if sections_of:
                sections = sections_of(d)
            elif scene.startswith("osm:"):
                sections = derived_sections(a, scene, d)
            else:
                sections = os.path.join(d, "sections.geojson")
            for v in vehicles:
                for k, s in enumerate(solvers):
                    jobs.append((d, v, sections, k, s))

    def work(job):
        d, v, sections, k, s = job
        out = os.path.join(d, f"{v}.{tag}{k}.csv")
        solve(a, os.path.join(d, v + ".obs"), sections, s, out)
        pl = []
        e, n = errors_3d(out, read_truth(os.path.join(d, v + ".truth.csv")), pl)
        return job, (e, n, pl)

    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        results = list(ex.map(work, jobs))
    errs = {k: [] for k in range(len(solvers))}
    nsat = {k: [] for k in range(len(solvers))}
    pls = {k: [] for k in range(len(solvers))}
    for (d, v, sections, k, s), (e, n, pl) in results:
        errs[k] += e
        nsat[k] += n
        pls[k] += pl
    base = [x for x in errs[0] if x is not None]
    base_median = statistics.median(base) if base else None
    rows = [table_row(s[0], errs[k], nsat[k], base_median) for k, s in enumerate(solvers)]
    for k, r in enumerate(rows):
        r["tpl"] = 100.0 * sum(pls[k]) / len(pls[k]) if pls[k] else None
    return rows, errs


def markdown_table(rows):
    out = ["| solver | epochs | availability % | mean satellites | median 3D error [m] | p95 [m] | gain over all-SV | H error > trench PL (valid fixes) |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        tpl = f"{r['tpl']:.2f} %" if r.get("tpl") is not None else ""
        out.append(f"| {r['solver']} | {r['epochs']} | {r['availability']:.1f} | {r['satellites']:.1f} | "
                   f"{r['median']:.2f} | {r['p95']:.1f} | {r['gain']:.0f} % | {tpl} |")
    return "\n".join(out)


def cdf_svg(path, title, curves):
    """A hand-drawn SVG of empirical CDFs (x: 3D error 0-50 m, y: share of epochs 0-1)."""
    w, h, l, b = 640, 400, 60, 50
    xmax = 50.0
    colours = ["#000000", "#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"]
    px = lambda x: l + (w - l - 20) * min(x, xmax) / xmax
    py = lambda y: h - b - (h - b - 30) * y
    s = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">',
         f'<rect width="{w}" height="{h}" fill="white"/>',
         f'<text x="{w / 2}" y="18" text-anchor="middle" font-size="14">{title}</text>']
    for i in range(0, 11):
        x = xmax * i / 10
        s.append(f'<line x1="{px(x)}" y1="{py(0)}" x2="{px(x)}" y2="{py(1)}" stroke="#ddd"/>')
        s.append(f'<text x="{px(x)}" y="{py(0) + 16}" text-anchor="middle">{x:.0f}</text>')
    for i in range(0, 6):
        y = i / 5
        s.append(f'<line x1="{px(0)}" y1="{py(y)}" x2="{px(xmax)}" y2="{py(y)}" stroke="#ddd"/>')
        s.append(f'<text x="{px(0) - 6}" y="{py(y) + 4}" text-anchor="end">{y:.1f}</text>')
    s.append(f'<text x="{(l + w) / 2}" y="{h - 12}" text-anchor="middle">3D error [m]</text>')
    s.append(f'<text x="16" y="{h / 2}" transform="rotate(-90 16 {h / 2})" text-anchor="middle">share of epochs</text>')
    for i, (name, errs) in enumerate(curves):
        n = len(errs)
        vals = sorted(e for e in errs if e is not None)
        pts = [(px(0), py(0))] + [(px(v), py((k + 1) / n)) for k, v in enumerate(vals) if v <= xmax * 1.02]
        c = colours[i % len(colours)]
        s.append(f'<polyline fill="none" stroke="{c}" stroke-width="2" points="' +
                 " ".join(f"{x:.1f},{y:.1f}" for x, y in pts) + '"/>')
        s.append(f'<line x1="{w - 230}" y1="{py(0.05) - 18 * i - 4}" x2="{w - 205}" y2="{py(0.05) - 18 * i - 4}" stroke="{c}" stroke-width="2"/>')
        s.append(f'<text x="{w - 200}" y="{py(0.05) - 18 * i}">{name}</text>')
    s.append("</svg>")
    open(path, "w").write("\n".join(s))


def confusion(a, scene):
    """Closed form (true sections, the section's P) against the tracer's labels, one run."""
    d = os.path.join(a.out, f"{scene_tag(scene)}-s{a.seeds[0]}-t{a.starts[0]}")
    vehicles = simulate(a, scene, a.seeds[0], a.starts[0], d)
    cm, extra = {}, []
    labels = {}
    for r in csv.DictReader(open(os.path.join(d, "labels.csv"))):
        labels[(r["vehicle"], round(float(r["tow"]), 1), f"{r['sys']}{int(r['prn']):02d}")] = r
    for v in vehicles:
        res = os.path.join(d, f"{v}.res.csv")
        solve(a, os.path.join(d, v + ".obs"), os.path.join(d, "sections.geojson"),
              ("keep", "track", "keep", []), os.path.join(d, f"{v}.keep.csv"), residuals=res)
        for r in csv.DictReader(open(res)):
            l = labels.get((v, round(float(r["tow"]), 1), r["sat"]))
            if not l or not r["class"]:
                continue
            truth = "NLOS" if l["class"] == "NLOS" else "LOS"
            cm[(truth, r["class"])] = cm.get((truth, r["class"]), 0) + 1
            if truth == "NLOS" and r["class"] == "NLOS":
                extra.append(abs(float(r["extra_m"]) - float(l["extra_m"])))
    return cm, extra


def perturbed_sections(src, dst, key, factor):
    j = json.load(open(src))
    for f in j["features"]:
        p = f["properties"]
        if key == "W":
            p["W"] = p["W"] * factor
        elif key == "H":
            for k in ("H", "H_left", "H_right"):
                if k in p:
                    p[k] = p[k] * factor
        elif key == "P":
            p["P"] = min(max(p.get("P", 0.5) * factor, p.get("P_min", 0.0)), p.get("P_max", 1.0))
        elif key == "azimuth":
            c = f["geometry"]["coordinates"]
            az = math.degrees(math.atan2((c[-1][0] - c[0][0]) * math.cos(math.radians(c[0][1])), c[-1][1] - c[0][1]))
            p["azimuth_deg"] = (p.get("azimuth_deg", az) + factor) % 360
    json.dump(j, open(dst, "w"))
    return dst


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("bin")
    ap.add_argument("data")
    ap.add_argument("out")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--starts", default="0,21600")
    ap.add_argument("--vehicles", type=int, default=4)
    ap.add_argument("--duration", type=int, default=600)
    ap.add_argument("--scenes", default="nantes,paris-xii,grands-boulevards,toulouse")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--svg", default="")
    ap.add_argument("--sensitivity", action="store_true")
    a = ap.parse_args()
    a.seeds = [int(s) for s in a.seeds.split(",")]
    a.starts = [int(s) for s in a.starts.split(",")]
    a.nav = os.path.join(a.data, NAV)
    os.makedirs(a.out, exist_ok=True)
    print(f"seeds {a.seeds}, starts {[start_iso(s) for s in a.starts]} GPST, {a.vehicles} vehicles x "
          f"{a.duration} s per run, GPS only (brdc1820.10n); the true sections of each scene, sections "
          "derived from the buildings (urbantoll trench derive) for OSM cities\n")
    for scene in a.scenes.split(","):
        rows, errs = evaluate_scene(a, scene, SOLVERS)
        print(f"### {scene}\n")
        print(markdown_table(rows))
        best = min((r for r in rows[1:] if r["availability"] >= rows[0]["availability"] - 1e-9),
                   key=lambda r: r["median"], default=None)
        if best:
            print(f"\nbest at no less than all-SV availability: **{best['solver']}**, gain {best['gain']:.0f} %")
        print()
        if a.svg:
            keep = [0, 1, 2, 3, 9, 11, 12]
            cdf_svg(os.path.join(a.svg, f"urban-trench-cdf-{scene_tag(scene)}.svg"), f"3D error CDF, {scene_tag(scene)} (simulated)",
                    [(SOLVERS[k][0], errs[k]) for k in keep])
        cm, extra = confusion(a, scene) if not scene.startswith("osm:") else ({}, [])
        tot = sum(cm.values())
        if tot:
            print(f"closed form vs tracer ({tot} satellite-epochs, seed {a.seeds[0]}): " +
              ", ".join(f"tracer {t} -> trench {c}: {n}" for (t, c), n in sorted(cm.items())))
        if extra:
            extra.sort()
            print(f"extra path |trench - tracer| on agreed NLOS: median {statistics.median(extra):.2f} m, "
                  f"p90 {extra[int(0.9 * (len(extra) - 1))]:.2f} m\n")
    if a.sensitivity:
        scene = "grands-boulevards"
        print(f"### sensitivity, {scene} (median 3D error [m], gain over all-SV)\n")
        picks = [SOLVERS[0], SOLVERS[1], SOLVERS[3], SOLVERS[11]]
        base_rows, _ = evaluate_scene(a, scene, picks)
        print("| sections | " + " | ".join(s[0] for s in picks[1:]) + " |")
        print("|---|" + "---|" * (len(picks) - 1))
        print("| true | " + " | ".join(f"{r['median']:.2f} ({r['gain']:.0f} %)" for r in base_rows[1:]) + " |")
        for key, factors in (("W", (0.8, 1.2)), ("H", (0.8, 1.2)), ("P", (0.8, 1.2)), ("azimuth", (-10, 10))):
            for fct in factors:
                tag = f"{key}{fct}"
                rows, _ = evaluate_scene(a, scene, picks, lambda d: perturbed_sections(
                    os.path.join(d, "sections.geojson"), os.path.join(d, f"sections-{tag}.geojson"), key, fct), tag=tag)
                label = f"{key} x{fct}" if key != "azimuth" else f"azimuth {fct:+d}°"
                print(f"| {label} | " + " | ".join(f"{r['median']:.2f} ({r['gain']:.0f} %)" for r in rows[1:]) + " |")
        print()


if __name__ == "__main__":
    main()
