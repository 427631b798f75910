#!/usr/bin/env python3
"""Map-aided positioning and road selection evaluation (docs/results/map-matching.md): simulated
fleets in OSM cities and paper scenes, the segment on every fix against the simulator's truth,
side by side with two baselines on fixes made without the map (nearest segment, HMM matcher).

Usage: bench/map_matching_eval.py BIN_DIR DATA_DIR OUT_DIR [--cities london,berlin,...]
       [--seeds 11,12] [--vehicles 8] [--duration 300] [--configs a,b,...] [--json FILE]
A city is `london`, `berlin` (tests/data), `osm:FILE` (any OpenStreetMap file) or `scene:NAME`
(a simulator scene: its roads.geojson is the map). Python 3 standard library only.

Metrics (per configuration, over every truth epoch of every vehicle):
  avail      share of epochs with a position
  seg        share of epochs whose segment is the true one (strict: same "<way>:<k>" id)
  seg_j      the same, also counting a neighbour of the true segment (they share a node) when the
             true position is within 2 m of it: at a junction the simulator's own label switches
             where the vehicle starts turning, a metre or two from the node
  route      length-weighted: the truth's distance travelled on epochs with the true segment
  along/cross  median |error| along and across the direction of travel (truth); h, 3d medians
--oracle adds `truth-nearest`: the segment nearest to the true position itself.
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
CITIES = {
    "london": "osm-london-st-georges/st_georges_cycletrack.osm",
    "berlin": "osm-berlin-neukoelln/neukolln.osm",
}
# name -> (solve flags or None for a baseline, baseline method, derived sections?)
CONFIGS = {
    "spp": (["--mode", "spp"], None, False),
    "track": (["--mode", "track"], None, False),
    "nearest": (None, "nearest", False),  # on track's fixes
    "hmm": (None, "hmm", False),  # on track's fixes
    "paper": (["--mode", "spp", "--road-selection", "residual", "--road-lag", "0"], None, False),
    "paper-fusion": (["--mode", "spp", "--road-method", "fusion", "--road-selection", "residual",
                      "--road-lag", "0"], None, False),
    "spp+map": (["--mode", "spp"], None, False),
    "spp+map lag0": (["--mode", "spp", "--road-lag", "0"], None, False),
    "fusion+map": (["--mode", "spp", "--road-method", "fusion"], None, False),
    "track+map": (["--mode", "track"], None, False),
    "track+map+trench": (["--mode", "track"], None, True),
    # the paper's Figs. 3-4: 3 satellites only, along or across the road axis
    "3-along spp+map": (["--mode", "spp", "--sat-subset", "along:3"], None, False),
    "3-across spp+map": (["--mode", "spp", "--sat-subset", "across:3"], None, False),
    "3-along track+map": (["--mode", "track", "--sat-subset", "along:3"], None, False),
    "3-across track+map": (["--mode", "track", "--sat-subset", "across:3"], None, False),
    "3-along spp": (["--mode", "spp", "--sat-subset", "along:3"], None, False),
}
MAP_CONFIGS = {"paper", "paper-fusion", "spp+map", "spp+map lag0", "fusion+map", "track+map",
               "track+map+trench", "3-along spp+map", "3-across spp+map", "3-along track+map",
               "3-across track+map"}
DEFAULT_CONFIGS = [c for c in CONFIGS if not c.startswith("3-")]


def run(cmd, check=True):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if check and r.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{r.stderr}")
    return r


def city_source(city, data):
    if city in CITIES:
        return ["--city", os.path.join(data, CITIES[city])], os.path.join(data, CITIES[city])
    if city.startswith("osm:"):
        return ["--city", city[4:]], city[4:]
    if city.startswith("scene:"):
        return ["--scene", city[6:]], None  # the map: the run's roads.geojson
    sys.exit(f"unknown city {city}")


def tag(city):
    return city.replace(":", "-").replace("/", "_").replace(".", "_")[-40:]


# --- geometry of the truth and of the roads -------------------------------------------------

class Roads:
    """Segments of a roads.geojson in a local east/north frame (metres)."""

    def __init__(self, path):
        g = json.load(open(path))
        first = g["features"][0]["geometry"]["coordinates"][0]
        self.lon0, self.lat0 = first[0], first[1]
        self.kx = math.cos(math.radians(self.lat0)) * 111320.0
        self.ky = 110540.0
        self.segs, self.nodes = {}, {}
        for f in g["features"]:
            c = f["geometry"]["coordinates"]
            a, b = self.en(c[0][0], c[0][1]), self.en(c[-1][0], c[-1][1])
            sid = str(f["properties"]["id"])
            self.segs[sid] = (a, b)
            self.nodes[sid] = (round(a[0], 1), round(a[1], 1)), (round(b[0], 1), round(b[1], 1))

    def en(self, lon, lat):
        return ((lon - self.lon0) * self.kx, (lat - self.lat0) * self.ky)

    def distance(self, p, sid):
        (ax, ay), (bx, by) = self.segs[sid]
        dx, dy = bx - ax, by - ay
        l2 = dx * dx + dy * dy
        t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / l2))
        return math.hypot(ax + t * dx - p[0], ay + t * dy - p[1])

    def nearest(self, p):
        return min(self.segs, key=lambda s: self.distance(p, s))

    def neighbours(self, a, b):
        if a not in self.nodes or b not in self.nodes:
            return False
        return bool(set(self.nodes[a]) & set(self.nodes[b]))


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def enu_rotation(lat_deg, lon_deg):
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    e = (-math.sin(lo), math.cos(lo), 0.0)
    n = (-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la))
    u = (math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la))
    return e, n, u


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def directions(truth):
    """Unit horizontal direction of travel (ENU) per truth row; a stopped vehicle keeps the last."""
    out, last = [], (0.0, 1.0)
    pts = [tuple(float(r[k]) for k in "xyz") for r in truth]
    for i, r in enumerate(truth):
        j0, j1 = max(0, i - 1), min(len(truth) - 1, i + 1)
        d = [pts[j1][k] - pts[j0][k] for k in range(3)]
        e, n, _ = enu_rotation(float(r["lat"]), float(r["lon"]))
        de, dn = dot(d, e), dot(d, n)
        if math.hypot(de, dn) > 0.5:
            last = (de / math.hypot(de, dn), dn / math.hypot(de, dn))
        out.append(last)
    return out


class Tally:
    def __init__(self):
        self.n = self.pos = self.seg = self.seg_j = 0
        self.len_all = self.len_ok = 0.0
        self.along, self.cross, self.h, self.d3 = [], [], [], []

    def add(self, t, nxt, direction, fix, roads):
        self.n += 1
        step = 0.0
        if nxt is not None:
            step = math.dist([float(t[k]) for k in "xyz"], [float(nxt[k]) for k in "xyz"])
        self.len_all += step
        seg = fix.get("segment", "") if fix else ""
        ok = seg != "" and seg == t["segment"]
        ok_j = ok
        if not ok and seg and roads is not None and roads.neighbours(seg, t["segment"]):
            p = roads.en(float(t["lon"]), float(t["lat"]))
            ok_j = roads.distance(p, seg) <= 2.0
        self.seg += ok
        self.seg_j += ok_j
        self.len_ok += step if ok else 0.0
        if not fix or not fix.get("x"):
            return
        self.pos += 1
        d = [float(fix[k]) - float(t[k]) for k in "xyz"]
        e, n, u = enu_rotation(float(t["lat"]), float(t["lon"]))
        de, dn, du = dot(d, e), dot(d, n), dot(d, u)
        self.along.append(abs(de * direction[0] + dn * direction[1]))
        self.cross.append(abs(-de * direction[1] + dn * direction[0]))
        self.h.append(math.hypot(de, dn))
        self.d3.append(math.sqrt(de * de + dn * dn + du * du))

    def row(self):
        med = lambda v: statistics.median(v) if v else float("nan")
        n = max(self.n, 1)
        return {
            "epochs": self.n, "avail": self.pos / n, "seg": self.seg / n, "seg_j": self.seg_j / n,
            "route": self.len_ok / self.len_all if self.len_all > 0 else float("nan"),
            "along": med(self.along), "cross": med(self.cross), "h": med(self.h), "d3": med(self.d3),
        }


# --- one city -------------------------------------------------------------------------------

def simulate(bin_dir, data, city, seed, vehicles, duration, out):
    src, _ = city_source(city, data)
    run([f"{bin_dir}/urbantoll", "sim", *src, "--nav", os.path.join(data, NAV), "--systems", "G",
         "--duration", str(duration), "--vehicles", str(vehicles), "--seed", str(seed), "--out", out,
         "--quiet"])


def derived_sections(bin_dir, roads_file, city, out):
    path = os.path.join(out, "derived-sections.geojson")
    if not os.path.exists(path):
        run([f"{bin_dir}/urbantoll", "trench", "derive", "--city", roads_file, "--out", path])
    return path if os.path.exists(path) else None


def solve_all(bin_dir, data, run_dir, roads_file, sections, name, flags):
    nav = os.path.join(data, NAV)
    jobs = []
    for v in sorted(f[:-4] for f in os.listdir(run_dir) if f.endswith(".obs")):
        out = os.path.join(run_dir, f"{v}.{name.replace(' ', '_').replace('+', 'p').replace(',', '')}.csv")
        cmd = [f"{bin_dir}/urbantoll", "solve", "--obs", os.path.join(run_dir, v + ".obs"), "--nav", nav,
               "--systems", "G", "--quiet", "--out", out, *flags]
        if name in MAP_CONFIGS:
            cmd += ["--roads", roads_file]
        if CONFIGS[name][2] and sections:
            cmd += ["--trench", sections]
        jobs.append((v, out, cmd))
    with ThreadPoolExecutor(max_workers=2) as ex:
        list(ex.map(lambda j: run(j[2]), jobs))
    return {v: out for v, out, _ in jobs}


def baseline_all(bin_dir, run_dir, roads_file, method, track_out):
    outs = {}
    for v, fixes in track_out.items():
        out = os.path.join(run_dir, f"{v}.{method}.csv")
        r = run([f"{bin_dir}/urbantoll", "roads", "match", "--roads", roads_file, "--fixes", fixes,
                 "--method", method, "--out", out, "--quiet"], check=False)
        if r.returncode != 0:
            return None  # no matcher in this build
        # the baseline's point is the matched point: keep the fix's columns for errors
        outs[v] = out
    return outs


def evaluate(run_dir, outputs, roads):
    tally = Tally()
    for v, path in outputs.items():
        truth = read_csv(os.path.join(run_dir, v + ".truth.csv"))
        fixes = {(r["week"], round(float(r["tow"]), 3)): r for r in read_csv(path)}
        dirs = directions(truth)
        for i, t in enumerate(truth):
            nxt = truth[i + 1] if i + 1 < len(truth) else None
            tally.add(t, nxt, dirs[i], fixes.get((t["week"], round(float(t["tow"]), 3))), roads)
    return tally


def oracle(run_dir, roads):
    """The segment nearest to the TRUE position, scored like the rest: how far the labels allow."""
    tally = Tally()
    for v in sorted(f[:-10] for f in os.listdir(run_dir) if f.endswith(".truth.csv") and f != "truth.csv"):
        truth = read_csv(os.path.join(run_dir, v + ".truth.csv"))
        dirs = directions(truth)
        for i, t in enumerate(truth):
            fix = dict(t)
            fix["segment"] = roads.nearest(roads.en(float(t["lon"]), float(t["lat"])))
            tally.add(t, truth[i + 1] if i + 1 < len(truth) else None, dirs[i], fix, roads)
    return tally


def run_city(a, city, seed):
    run_dir = os.path.join(a.out, f"{tag(city)}-s{seed}")
    os.makedirs(run_dir, exist_ok=True)
    if not os.path.exists(os.path.join(run_dir, "truth.csv")):
        simulate(a.bin, a.data, city, seed, a.vehicles, a.duration, run_dir)
    _, roads_file = city_source(city, a.data)
    roads_file = roads_file or os.path.join(run_dir, "roads.geojson")
    roads = Roads(os.path.join(run_dir, "roads.geojson"))
    # OSM cities: sections derived from the buildings; simulator scenes: their true sections
    sections = (os.path.join(run_dir, "sections.geojson") if city.startswith("scene:")
                else derived_sections(a.bin, roads_file, city, run_dir))
    results, outs = {}, {}
    if a.oracle:
        results["truth-nearest"] = oracle(run_dir, roads)
    for name in a.configs:
        flags, method, _ = CONFIGS[name]
        if method:
            if "track" not in outs:
                outs["track"] = solve_all(a.bin, a.data, run_dir, roads_file, sections, "track",
                                          CONFIGS["track"][0])
            o = baseline_all(a.bin, run_dir, roads_file, method, outs["track"])
            if o is None:
                continue
        else:
            o = solve_all(a.bin, a.data, run_dir, roads_file, sections, name, flags)
        outs[name] = o
        results[name] = evaluate(run_dir, o, roads)
    return results


def main():
    p = argparse.ArgumentParser()
    p.add_argument("bin")
    p.add_argument("data")
    p.add_argument("out")
    p.add_argument("--cities", default="london,berlin")
    p.add_argument("--seeds", default="11,12")
    p.add_argument("--vehicles", type=int, default=8)
    p.add_argument("--duration", type=int, default=300)
    p.add_argument("--configs", default=",".join(DEFAULT_CONFIGS))
    p.add_argument("--json", help="write the table as JSON too")
    p.add_argument("--oracle", action="store_true",
                   help="also score the segment nearest to the true position (what the labels allow)")
    a = p.parse_args()
    a.configs = a.configs.split(",")
    for c in a.configs:
        if c not in CONFIGS:
            sys.exit(f"unknown config {c}: one of {', '.join(CONFIGS)}")
    os.makedirs(a.out, exist_ok=True)
    table = {}
    for city in a.cities.split(","):
        total = {}
        for seed in (int(s) for s in a.seeds.split(",")):
            for name, t in run_city(a, city, seed).items():
                acc = total.setdefault(name, Tally())
                for k in ("n", "pos", "seg", "seg_j", "len_all", "len_ok"):
                    setattr(acc, k, getattr(acc, k) + getattr(t, k))
                for k in ("along", "cross", "h", "d3"):
                    getattr(acc, k).extend(getattr(t, k))
        table[city] = {name: t.row() for name, t in total.items()}
        print(f"\n## {city} (seeds {a.seeds}, {a.vehicles} vehicles x {a.duration} s, GPS)")
        print("| config | epochs | avail | segment | segment (junction) | route (length) | along | cross | H | 3D |")
        print("|---|---|---|---|---|---|---|---|---|---|")
        for name, r in table[city].items():
            print(f"| {name} | {r['epochs']} | {100 * r['avail']:.2f} % | {100 * r['seg']:.2f} % | "
                  f"{100 * r['seg_j']:.2f} % | {100 * r['route']:.2f} % | {r['along']:.2f} m | "
                  f"{r['cross']:.2f} m | {r['h']:.2f} m | {r['d3']:.2f} m |")
        sys.stdout.flush()
    if a.json:
        json.dump(table, open(a.json, "w"), indent=1)


if __name__ == "__main__":
    main()
