#!/usr/bin/env python3
"""Distance-based charging evaluation (issue 12, docs/results/tolling.md): a simulated fleet drives
the London St George's network across the Congestion Charge Zone boundary; `urbantoll solve`
charges it; the charged metres are compared per vehicle and zone with an independent truth oracle.

Usage: bench/tolling_eval.py BIN_DIR DATA_DIR OUT_DIR [--seeds 101,102,103] [--vehicles 20]
       [--duration 600] [--outside-vehicles 3] [--boundary-vehicles 2] [--crossing-vehicles 3]
       [--zones PATH]
       [--tariffs PATH] [--configs track,track+trench] [--jobs 1] [--json FILE] [--md FILE]
       [--charges FILE] [--write-truth-charges FILE] [--merge-zones] [--self-test]
Python 3 standard library only. DATA_DIR is tests/data.

Targets (issue 12): over >= 50 vehicles on held-out seeds, the charged distance within 1 % of the
truth per trip (p95), no trip charged for a zone it did not enter, none missed.

Fleet, per seed (seeds 101-103 are used by no test and no other evaluation):
  random    --vehicles random routes for --duration s (they cross the boundary many times)
  outside   vehicles on OUTSIDE_ROUTE, the Elephant and Castle southern arm, 11-30 m outside the
            zone, then parked at its end: must not be charged
  boundary  vehicles on BOUNDARY_ROUTE, the Elephant and Castle arm whose centre line runs
            0.75-2.1 m outside the zone boundary, then parked 0.95 m from it: must not be charged
  crossing  vehicles on CROSSING_ROUTE: Newington Butts into the zone (~29 m inside) and out again
Runs are cached in OUT_DIR/<fleet>-s<seed> and reused.

Truth oracle (independent of the C++ code):
  1. Each truth position is moved back onto its truth segment's centre line (minus `lateral` along
     the segment's right normal) and projected onto it (arc position clamped to the segment).
  2. Consecutive epochs are joined along the network: same segment -> along it; segments sharing a
     node (node = end point, east/north rounded to 0.1 m) -> through that node; otherwise the
     shortest path (Dijkstra over roads.geojson, one-way rules kept) between the two positions.
  3. The path polyline is clipped to every zone exactly: its edges are cut at every intersection
     with a zone ring; each piece is inside when its midpoint is inside an outer ring and not
     inside a hole of the same polygon, or on any ring (a stretch on the boundary counts as inside,
     as libtolling's zones do). Times along the path are interpolated linearly in arc length
     between epochs (1 s apart: an entry time is known to a fraction of a second).
  Projection: local tangent plane at the network's first vertex, east = N cos(lat0) dlon,
  north = M dlat (WGS-84 radii of curvature at lat0). Its distance error grows with the distance
  from the origin (the plane's scale error, ~tan(lat) d/R): 4e-5 relative at 1.3 km (the network
  spans < 1 km: 250 times below the 1 % target), 2.4e-4 at 6.6 km (--self-test, against ECEF
  chords); the CCZ area it gives (21.38 km^2; TfL: ~21 km^2) is good to ~0.1 %.

Metrics (per configuration; a vehicle's run is one truth trip; charged = the sum of distance_m over
all its rows for that zone, all trips and evidence classes, the split by evidence also given):
  rel err   |charged - truth| / truth, vehicles that entered; p50/p95/max, over all of them and
            over those with >= 50 m inside (below, 1 % is a few decimetres: a metre-level question)
  false     charged (any row) for a zone never entered (count, charged metres)
  missed    entered but no row (count, truth metres)
  entries   truth stretches inside (entries) vs charged stretches (rows merged when contiguous in
            time), matched by time overlap; |start|/|end| time differences of matched stretches
Zones are the features of the zones file (id: property id, else zone, else name, else
as libtolling reads them: a file without ids is one zone named after its stem); --merge-zones compares the union of all features instead.
"""
import argparse
import csv
import datetime
import heapq
import json
import math
import os
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

NAV = "rtklib-static-2005/brdc1820.10n"
CITY = "osm-london-st-georges/st_georges_cycletrack.osm"
ZONES = "zones/london-ccz/london-ccz.json"
# The fleet drives on a weekday morning inside the example tariff's charging hours (07:00-18:00
# London time; 2010-07-01, a Thursday, is the navigation file's day): outside them nothing is charged.
START = "2010-07-01T08:00:00"
TARIFFS = "deploy/examples/london-ccz-tariff.json"  # relative to the repository
SEEDS = "101,102,103"
# Elephant and Castle southern arm to Newington Butts, centre line 11-30 m outside the zone
OUTSIDE_ROUTE = ("749074724:0,967715635:0," + ",".join(f"384614787:{k}" for k in range(8)) + "," +
                 ",".join(f"384614786:{k}" for k in range(6)) + ",1136848146:0," +
                 ",".join(f"692658555:{k}" for k in range(3)) + "," +
                 ",".join(f"504903036:{k}" for k in range(3)))
# Elephant and Castle eastern arm, the stretch whose centre line runs 0.75-2.1 m outside the zone
# boundary (before and after it the centre line dips 0.4-0.7 m into the polygon)
BOUNDARY_ROUTE = ("207816746:2," + ",".join(f"967715640:{k}" for k in range(3)) + "," +
                  ",".join(f"43873683:{k}" for k in range(3)))
# Newington Butts (outside) into the zone at the gyratory's north-west corner (about 29 m inside) and
# out again down the southern arm: the only in-and-out paths this extract has (its other exits
# from the zone run off the map)
CROSSING_ROUTE = (",".join(f"38893561:{k}" for k in range(7)) + ",692657140:0,692657140:1," +
                  ",".join(f"24935826:{k}" for k in range(4)) + ",749104030:0,749104030:1," +
                  ",".join(f"207816746:{k}" for k in range(3)) + "," +
                  ",".join(f"967715640:{k}" for k in range(3)) + "," +
                  ",".join(f"384169727:{k}" for k in range(4)) + "," + OUTSIDE_ROUTE.split(",", 2)[2])
OUTSIDE_DURATION_S = 300  # enough to drive either route (< 250 m) and stay parked near the zone
CONFIGS = {
    "track": ["--mode", "track"],
    "track+trench": ["--mode", "track", "--trench", "@sections"],
    # The distance as measured: degraded metres billed in full (the default policy, lower_bound,
    # deducts each degraded record's end uncertainties: a bound, not an estimate).
    "track/measured": ["--mode", "track", "--degraded", "charge"],
    "track+trench/measured": ["--mode", "track", "--trench", "@sections", "--degraded", "charge"],
}
SMALL_INSIDE_M = 50.0  # below this a 1 % target is a few decimetres (reported separately)
NODE_ROUND_M = 0.1  # map_matching_eval's node identity: end points rounded to 0.1 m
EPS_M = 1e-9  # on-ring tolerance of the point-in-zone test (coordinates are metres, ~1e3)
GPS_EPOCH = datetime.datetime(1980, 1, 6, tzinfo=datetime.timezone.utc)
# UTC dates from which GPS - UTC is n seconds (IERS bulletin C; none since 2017)
LEAPS = [(datetime.datetime(y, m, 1, tzinfo=datetime.timezone.utc), n) for y, m, n in [
    (1981, 7, 1), (1982, 7, 2), (1983, 7, 3), (1985, 7, 4), (1988, 1, 5), (1990, 1, 6), (1991, 1, 7),
    (1992, 7, 8), (1993, 7, 9), (1994, 7, 10), (1996, 1, 11), (1997, 7, 12), (1999, 1, 13),
    (2006, 1, 14), (2009, 1, 15), (2012, 7, 16), (2015, 7, 17), (2017, 1, 18)]]


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def run(cmd, what):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stderr.strip()}")
    return r


def pct(values, q):
    """Percentile q (0..100) by linear interpolation between order statistics."""
    if not values:
        return float("nan")
    v = sorted(values)
    k = (len(v) - 1) * q / 100.0
    lo = math.floor(k)
    hi = min(lo + 1, len(v) - 1)
    return v[lo] + (v[hi] - v[lo]) * (k - lo)


# --- time -----------------------------------------------------------------------------------

def gps_to_utc(week, tow):
    t = GPS_EPOCH + datetime.timedelta(weeks=week, seconds=tow)
    leap = 0
    for when, n in LEAPS:
        if t - datetime.timedelta(seconds=n) >= when:
            leap = n
    return t - datetime.timedelta(seconds=leap)


def utc_seconds(dt):
    return (dt - GPS_EPOCH).total_seconds()


def parse_iso(text):
    t = text.strip().replace("Z", "+00:00")
    dt = datetime.datetime.fromisoformat(t)
    if dt.tzinfo is None:
        dt = dt.replace(tzinfo=datetime.timezone.utc)
    return dt


def iso(dt):
    return dt.astimezone(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%f")[:-3] + "Z"


# --- local frame ----------------------------------------------------------------------------

class Frame:
    """Local tangent plane at (lat0, lon0): east/north metres from WGS-84 radii of curvature."""
    A, F = 6378137.0, 1 / 298.257223563

    def __init__(self, lon0, lat0):
        self.lon0, self.lat0 = lon0, lat0
        e2 = self.F * (2 - self.F)
        s = math.sin(math.radians(lat0))
        w = math.sqrt(1 - e2 * s * s)
        m = self.A * (1 - e2) / w ** 3  # meridian radius of curvature
        n = self.A / w  # prime vertical
        self.kx = n * math.cos(math.radians(lat0)) * math.pi / 180.0
        self.ky = m * math.pi / 180.0

    def en(self, lon, lat):
        return ((lon - self.lon0) * self.kx, (lat - self.lat0) * self.ky)

    @classmethod
    def ecef(cls, lon, lat, h=0.0):
        e2 = cls.F * (2 - cls.F)
        la, lo = math.radians(lat), math.radians(lon)
        n = cls.A / math.sqrt(1 - e2 * math.sin(la) ** 2)
        return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
                (n * (1 - e2) + h) * math.sin(la))


# --- planar geometry ------------------------------------------------------------------------

def sub(a, b):
    return (a[0] - b[0], a[1] - b[1])


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def lerp(a, b, t):
    return (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)


def point_segment_distance(p, a, b):
    d = sub(b, a)
    l2 = d[0] * d[0] + d[1] * d[1]
    t = 0.0 if l2 == 0 else max(0.0, min(1.0, ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / l2))
    return math.hypot(a[0] + t * d[0] - p[0], a[1] + t * d[1] - p[1])


def edge_params(p, q, a, b):
    """Parameters t in [0, 1] along p->q where it meets segment a-b (both ends of an overlap)."""
    r, s = sub(q, p), sub(b, a)
    den = cross(r, s)
    ap = sub(a, p)
    if abs(den) > 1e-12 * (math.hypot(*r) * math.hypot(*s) + 1e-300):
        t, u = cross(ap, s) / den, cross(ap, r) / den
        return [t] if -1e-12 <= t <= 1 + 1e-12 and -1e-12 <= u <= 1 + 1e-12 else []
    if abs(cross(ap, r)) > 1e-9 * (math.hypot(*r) + 1e-300):
        return []  # parallel, apart
    rr = r[0] * r[0] + r[1] * r[1]
    if rr == 0:
        return []
    out = [((x[0] - p[0]) * r[0] + (x[1] - p[1]) * r[1]) / rr for x in (a, b)]
    return [t for t in out if 0.0 <= t <= 1.0]


def ring_area(ring):
    return 0.5 * sum(cross(ring[i], ring[i + 1]) for i in range(len(ring) - 1))


def in_ring(p, ring):
    """Even-odd rule; the point is strictly inside or outside (boundary handled by the caller)."""
    x, y = p
    inside = False
    for i in range(len(ring) - 1):
        (x1, y1), (x2, y2) = ring[i], ring[i + 1]
        if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
            inside = not inside
    return inside


class PlanarZone:
    """One zone in the frame: polygons (outer ring, holes), ring edges bucketed in a grid."""
    CELL_M = 25.0  # grid cell: path edges are < 30 m, ring edges mostly shorter

    def __init__(self, zid, name, polygons):
        self.id, self.name, self.polygons = zid, name, polygons  # [[outer, hole, ...], ...]
        self.grid = {}
        for poly in polygons:
            for ring in poly:
                for i in range(len(ring) - 1):
                    for c in self.cells(ring[i], ring[i + 1]):
                        self.grid.setdefault(c, []).append((ring[i], ring[i + 1]))

    def cells(self, a, b):
        x0, x1 = sorted((a[0], b[0]))
        y0, y1 = sorted((a[1], b[1]))
        for i in range(math.floor(x0 / self.CELL_M), math.floor(x1 / self.CELL_M) + 1):
            for j in range(math.floor(y0 / self.CELL_M), math.floor(y1 / self.CELL_M) + 1):
                yield (i, j)

    def ring_edges_near(self, p, q):
        seen = set()
        for c in self.cells(p, q):
            for e in self.grid.get(c, ()):
                if id(e) not in seen:
                    seen.add(id(e))
                    yield e

    def on_boundary(self, p):
        for c in self.cells(p, p):
            for a, b in self.grid.get(c, ()):
                if point_segment_distance(p, a, b) <= EPS_M:
                    return True
        return False

    def contains(self, p):
        if self.on_boundary(p):
            return True
        return any(in_ring(p, poly[0]) and not any(in_ring(p, h) for h in poly[1:])
                   for poly in self.polygons)

    def area_m2(self):
        return sum(abs(ring_area(poly[0])) - sum(abs(ring_area(h)) for h in poly[1:])
                   for poly in self.polygons)

    def clip(self, pts):
        """Intervals [from_m, to_m] of the polyline pts (list of (x, y)) inside the zone."""
        out, s0, status, met = [], 0.0, None, True
        for i in range(len(pts) - 1):
            p, q = pts[i], pts[i + 1]
            length = math.dist(p, q)
            if length == 0:
                continue
            raw = [t for a, b in self.ring_edges_near(p, q) for t in edge_params(p, q, a, b)]
            met = met or bool(raw)
            ts = sorted({0.0, 1.0, *(min(1.0, max(0.0, t)) for t in raw)})
            for k in range(len(ts) - 1):
                t0, t1 = ts[k], ts[k + 1]
                if t1 <= t0:
                    continue
                # the status can change only where the path meets a ring: recompute after that only
                if met:
                    status = self.contains(lerp(p, q, 0.5 * (t0 + t1)))
                    met = bool(raw) and k < len(ts) - 2
                if status:
                    a_m, b_m = s0 + t0 * length, s0 + t1 * length
                    if out and abs(out[-1][1] - a_m) <= 1e-9:
                        out[-1][1] = b_m
                    else:
                        out.append([a_m, b_m])
            s0 += length
        return out


def zone_id(props, index):
    for k in ("id", "zone", "name"):
        if props.get(k) not in (None, ""):
            return str(props[k])
    return f"zone-{index}"


def load_zones(path, frame, merge=False):
    """GeoJSON FeatureCollection / Feature / geometry (Polygon, MultiPolygon) -> PlanarZones.
    Within a Polygon, rings after the first are holes (GeoJSON); separate polygons are separate
    areas of the zone, unless a ring lies inside another polygon's outer ring (reported)."""
    g = json.load(open(path))
    feats = g["features"] if g.get("type") == "FeatureCollection" else [
        g if g.get("type") == "Feature" else {"type": "Feature", "properties": {}, "geometry": g}]
    zones = []
    for i, f in enumerate(feats):
        geom = f["geometry"]
        polys = [geom["coordinates"]] if geom["type"] == "Polygon" else geom["coordinates"]
        polygons = [[[frame.en(c[0], c[1]) for c in ring] for ring in poly] for poly in polys]
        props = f.get("properties") or {}
        zones.append(PlanarZone(zone_id(props, i), props.get("name") or props.get("BOUNDARY") or "",
                                polygons))
    if merge:
        return [PlanarZone("*", "union of all features", [p for z in zones for p in z.polygons])]
    # As libtolling reads them (docs/tolling.md, "Zones"): features sharing an id are one zone; a
    # file none of whose features has an id is one zone named after the file's stem.
    if all(not any((f.get("properties") or {}).get(k) not in (None, "") for k in ("id", "zone", "name"))
           for f in feats):
        stem = os.path.splitext(os.path.basename(path))[0]
        return [PlanarZone(stem, stem, [p for z in zones for p in z.polygons])]
    merged = {}
    for z in zones:
        merged.setdefault(z.id, (z.name, []))[1].extend(z.polygons)
    return [PlanarZone(zid, name, polys) for zid, (name, polys) in merged.items()]


def ring_relations(zones):
    """For each polygon's outer ring: how many of its vertices lie inside each other outer ring."""
    outers = [(z.id, k, poly[0]) for z in zones for k, poly in enumerate(z.polygons)]
    rel = []
    for zi, ki, ri in outers:
        for zj, kj, rj in outers:
            if (zi, ki) != (zj, kj):
                n = sum(in_ring(p, rj) for p in ri[:-1])
                if n:
                    rel.append(f"{zi}#{ki}: {n}/{len(ri) - 1} vertices inside {zj}#{kj}")
    return rel


# --- road network and truth path ------------------------------------------------------------

class Roads:
    """Segments of a roads.geojson in the frame, with the directed graph of their end nodes."""

    def __init__(self, path=None, frame=None, features=None):
        feats = features if features is not None else json.load(open(path))["features"]
        if frame is None:
            c0 = feats[0]["geometry"]["coordinates"][0]
            frame = Frame(c0[0], c0[1])
        self.frame = frame
        self.segs, self.ends, self.oneway, self.cum = {}, {}, {}, {}
        self.adj = {}
        for f in feats:
            sid = str(f["properties"]["id"])
            pts = [frame.en(c[0], c[1]) for c in f["geometry"]["coordinates"]]
            self.segs[sid] = pts
            cum = [0.0]
            for i in range(len(pts) - 1):
                cum.append(cum[-1] + math.dist(pts[i], pts[i + 1]))
            self.cum[sid] = cum
            a, b = self.node(pts[0]), self.node(pts[-1])
            self.ends[sid] = (a, b)
            self.oneway[sid] = bool(f["properties"].get("oneway", False))
            self.adj.setdefault(a, []).append((b, cum[-1], sid))
            if not self.oneway[sid]:
                self.adj.setdefault(b, []).append((a, cum[-1], sid))

    @staticmethod
    def node(p):
        return (round(p[0] / NODE_ROUND_M), round(p[1] / NODE_ROUND_M))

    def length(self, sid):
        return self.cum[sid][-1]

    def centre(self, sid, p, lateral_m):
        """Arc position on sid of the centre-line point under p (p minus lateral * right normal)."""
        pts, cum = self.segs[sid], self.cum[sid]
        best = None
        for i in range(len(pts) - 1):
            a, b = pts[i], pts[i + 1]
            seg_len = cum[i + 1] - cum[i]
            if seg_len == 0:
                continue
            d = ((b[0] - a[0]) / seg_len, (b[1] - a[1]) / seg_len)
            right = (d[1], -d[0])
            c = (p[0] - lateral_m * right[0], p[1] - lateral_m * right[1])
            t = max(0.0, min(seg_len, (c[0] - a[0]) * d[0] + (c[1] - a[1]) * d[1]))
            off = math.dist(c, (a[0] + t * d[0], a[1] + t * d[1]))
            if best is None or off < best[0]:
                best = (off, cum[i] + t)
        return best[1], best[0]

    def point_at(self, sid, s):
        pts, cum = self.segs[sid], self.cum[sid]
        for i in range(len(pts) - 1):
            if s <= cum[i + 1] or i == len(pts) - 2:
                seg_len = cum[i + 1] - cum[i]
                return lerp(pts[i], pts[i + 1], 0.0 if seg_len == 0 else (s - cum[i]) / seg_len)
        return pts[0]

    def along(self, sid, s0, s1):
        """Points of sid from arc s0 to arc s1 (either direction), inner vertices included."""
        pts, cum = self.segs[sid], self.cum[sid]
        inner = [pts[i] for i in range(1, len(pts) - 1) if min(s0, s1) < cum[i] < max(s0, s1)]
        if s1 < s0:
            inner.reverse()
        return [self.point_at(sid, s0), *inner, self.point_at(sid, s1)]

    def node_point(self, sid, which):
        return self.segs[sid][0] if which == 0 else self.segs[sid][-1]

    def dijkstra(self, src, dst):
        """Shortest directed path src -> dst: (length, [(segment, reversed?), ...]) or None."""
        dist, prev, heap = {src: 0.0}, {}, [(0.0, src)]
        while heap:
            d, u = heapq.heappop(heap)
            if u == dst:
                path, x = [], dst
                while x != src:
                    x, sid = prev[x]
                    path.append(sid)
                return d, path[::-1]
            if d > dist.get(u, math.inf):
                continue
            for v, w, sid in self.adj.get(u, ()):
                if d + w < dist.get(v, math.inf):
                    dist[v], prev[v] = d + w, (u, sid)
                    heapq.heappush(heap, (d + w, v))
        return None

    def step(self, sa, s_a, sb, s_b):
        """Network path from (segment sa, arc s_a) to (sb, s_b): (points, kind)."""
        if sa == sb:
            return self.along(sa, s_a, s_b), "same"
        shared = set(self.ends[sa]) & set(self.ends[sb])
        if shared:
            best = None
            for n in shared:
                ia, ib = self.ends[sa].index(n), self.ends[sb].index(n)
                ea = self.length(sa) if ia == 1 else 0.0
                eb = self.length(sb) if ib == 1 else 0.0
                pts = self.along(sa, s_a, ea) + self.along(sb, eb, s_b)[1:]
                cost = abs(ea - s_a) + abs(eb - s_b)
                if best is None or cost < best[0]:
                    best = (cost, pts)
            return best[1], "adjacent"
        best = None
        exits = [1] if self.oneway[sa] else [0, 1]
        entries = [0] if self.oneway[sb] else [0, 1]
        for ia in exits:
            ea = self.length(sa) if ia == 1 else 0.0
            for ib in entries:
                eb = self.length(sb) if ib == 1 else 0.0
                r = self.dijkstra(self.ends[sa][ia], self.ends[sb][ib])
                if r is None:
                    continue
                cost = abs(ea - s_a) + r[0] + abs(eb - s_b)
                if best is None or cost < best[0]:
                    best = (cost, ia, ib, r[1])
        if best is None:
            return None, "unconnected"
        _, ia, ib, path = best
        ea = self.length(sa) if ia == 1 else 0.0
        eb = self.length(sb) if ib == 1 else 0.0
        pts = self.along(sa, s_a, ea)
        node = self.ends[sa][ia]
        for sid in path:
            rev = self.ends[sid][0] != node
            pts += self.along(sid, self.length(sid) if rev else 0.0, 0.0 if rev else self.length(sid))[1:]
            node = self.ends[sid][0 if rev else 1]
        pts += self.along(sb, eb, s_b)[1:]
        return pts, "shortest"


def truth_path(roads, rows, stats):
    """The vehicle's centre-line path: list of (x, y, t_utc_s), t interpolated in arc length."""
    path, prev = [], None
    for r in rows:
        sid = r["segment"]
        if sid not in roads.segs:
            sys.exit(f"truth segment {sid} (vehicle {r['vehicle']}) not in roads.geojson")
        p = roads.frame.en(float(r["lon"]), float(r["lat"]))
        s, off = roads.centre(sid, p, float(r["lateral"]))
        stats["max_centre_offset_m"] = max(stats.get("max_centre_offset_m", 0.0), off)
        t = utc_seconds(gps_to_utc(int(r["week"]), float(r["tow"])))
        cur = (sid, s, t, p)
        if prev is None:
            q = roads.point_at(sid, s)
            path.append((q[0], q[1], t))
        else:
            pts, kind = roads.step(prev[0], prev[1], sid, s)
            stats[kind] = stats.get(kind, 0) + 1
            if pts is None:
                log(f"warning: vehicle {r['vehicle']}: no network path {prev[0]} -> {sid}: straight line")
                pts = [roads.point_at(prev[0], prev[1]), roads.point_at(sid, s)]
            seg_lengths = [math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
            total = sum(seg_lengths)
            chord = math.dist(prev[3], p)
            # a network step much longer than the antenna's own move: a detour the truth did not take
            if total > 1.5 * chord + 5.0:
                stats["suspicious_steps"] = stats.get("suspicious_steps", 0) + 1
                log(f"  note: vehicle {r['vehicle']} tow {r['tow']}: {kind} step {prev[0]} -> {sid} "
                    f"{total:.1f} m for an antenna move of {chord:.1f} m")
            stats["path_m"] = stats.get("path_m", 0.0) + total
            stats["chord_m"] = stats.get("chord_m", 0.0) + chord
            acc = 0.0
            for i in range(1, len(pts)):
                acc += seg_lengths[i - 1]
                f = acc / total if total > 0 else 1.0
                path.append((pts[i][0], pts[i][1], prev[2] + f * (t - prev[2])))
        prev = cur
    return path


def clip_truth(zone, path):
    """Truth inside a zone: (metres, [(enter_t, exit_t, metres), ...]) from a timed polyline."""
    pts = [(x, y) for x, y, _ in path]
    cum = [0.0]
    for i in range(len(pts) - 1):
        cum.append(cum[-1] + math.dist(pts[i], pts[i + 1]))

    def time_at(s):
        lo, hi = 0, len(cum) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            lo, hi = (mid, hi) if cum[mid] <= s else (lo, mid)
        seg = cum[hi] - cum[lo]
        f = 0.0 if seg == 0 else (s - cum[lo]) / seg
        return path[lo][2] + f * (path[hi][2] - path[lo][2])

    iv = zone.clip(pts) if len(pts) >= 2 else []
    return sum(b - a for a, b in iv), [(time_at(a), time_at(b), b - a) for a, b in iv]


# --- fleet ----------------------------------------------------------------------------------

def fleets(a):
    out = []
    for seed in a.seeds:
        out.append((f"random-s{seed}", seed, a.vehicles, a.duration, None))
        if a.outside_vehicles:
            out.append((f"outside-s{seed}", seed, a.outside_vehicles, OUTSIDE_DURATION_S, OUTSIDE_ROUTE))
        if a.crossing_vehicles:
            out.append((f"crossing-s{seed}", seed, a.crossing_vehicles, OUTSIDE_DURATION_S, CROSSING_ROUTE))
        if a.boundary_vehicles:
            out.append((f"boundary-s{seed}", seed, a.boundary_vehicles, OUTSIDE_DURATION_S, BOUNDARY_ROUTE))
    return out


def simulate(a, name, seed, vehicles, duration, route):
    run_dir = os.path.join(a.out, name)
    if os.path.exists(os.path.join(run_dir, "truth.csv")):
        return run_dir, None
    cmd = [f"{a.bin}/urbantoll", "sim", "--city", os.path.join(a.data, CITY), "--nav",
           os.path.join(a.data, NAV), "--systems", "G", "--duration", str(duration), "--vehicles",
           str(vehicles), "--seed", str(seed), "--start", START, "--out", run_dir, "--quiet"]
    if route:
        cmd += ["--route", route]
    t0 = time.monotonic()
    run(cmd, "urbantoll sim")
    return run_dir, time.monotonic() - t0


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def truth_of_run(run_dir, zones, merge):
    """{vehicle: {zone_id: (metres, intervals)}}, step statistics."""
    first = json.load(open(os.path.join(run_dir, "roads.geojson")))["features"][0]
    c0 = first["geometry"]["coordinates"][0]
    roads = Roads(os.path.join(run_dir, "roads.geojson"), Frame(c0[0], c0[1]))
    planar = load_zones(zones, roads.frame, merge)
    by_vehicle = {}
    for r in read_csv(os.path.join(run_dir, "truth.csv")):
        by_vehicle.setdefault(r["vehicle"], []).append(r)
    stats, truth, lengths = {}, {}, {}
    for v, rows in sorted(by_vehicle.items()):
        rows.sort(key=lambda r: (int(r["week"]), float(r["tow"])))
        path = truth_path(roads, rows, stats)
        lengths[v] = sum(math.dist(path[i][:2], path[i + 1][:2]) for i in range(len(path) - 1))
        truth[v] = {z.id: clip_truth(z, path) for z in planar}
        truth[v]["_trip"] = iso(gps_to_utc(int(rows[0]["week"]), float(rows[0]["tow"])))
    return truth, stats, lengths, planar


def write_truth_charges(path, runs):
    """charges.csv rows from the oracle (development of the comparison: NOT the system)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["run", "vehicle", "zone", "trip", "start", "end", "distance_m", "amount_minor",
                    "currency", "evidence"])
        for run_name, (truth, *_rest) in runs.items():
            for v, zs in truth.items():
                for zid, val in zs.items():
                    if zid == "_trip":
                        continue
                    metres, iv = val
                    for (t0, t1, d) in iv:
                        f0 = GPS_EPOCH + datetime.timedelta(seconds=t0)
                        f1 = GPS_EPOCH + datetime.timedelta(seconds=t1)
                        w.writerow([run_name, v, zid, zs["_trip"], iso(f0), iso(f1), f"{d:.6f}", 0,
                                    "GBP", "good"])


# --- the system -----------------------------------------------------------------------------

def solve_run(a, run_dir, config, sections):
    out = os.path.join(a.out, "solve", config.replace("+", "_").replace("/", "-"), os.path.basename(run_dir))
    charges = os.path.join(out, "charges.csv")
    if os.path.exists(charges):
        return charges
    os.makedirs(out, exist_ok=True)
    flags = [sections if f == "@sections" else f for f in CONFIGS[config]]
    cmd = [f"{a.bin}/urbantoll", "solve", "--obs", run_dir, "--nav", os.path.join(a.data, NAV),
           "--systems", "G", "--roads", os.path.join(a.data, CITY), *flags, "--zones", a.zones,
           "--tariffs", a.tariffs, "--charges", charges + ".part", "--out",
           os.path.join(out, "fixes.csv"), "--quiet"]
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        msg = r.stderr.strip()
        hint = ""
        if any(k in msg for k in ("--charges", "--zones", "--tariffs", "--obs", "xtraction", "not exist",
                                  "directory")):
            hint = ("\nthis `urbantoll solve` has no charging yet (issue 12: --obs DIR, --zones, "
                    "--tariffs, --charges); use a build with them, or --charges FILE to compare an "
                    "existing charges.csv")
        sys.exit(f"urbantoll solve failed (exit {r.returncode}): {' '.join(cmd)}\n{msg}{hint}")
    os.replace(charges + ".part", charges)
    return charges


def derived_sections(a):
    path = os.path.join(a.out, "derived-sections.geojson")
    if not os.path.exists(path):
        run([f"{a.bin}/urbantoll", "trench", "derive", "--city", os.path.join(a.data, CITY), "--out",
             path], "urbantoll trench derive")
    return path


def read_charges(path, run_name=None):
    """{(run, vehicle): [row, ...]}; a `run` column (our truth charges) selects rows by run."""
    rows = read_csv(path)
    need = {"vehicle", "zone", "trip", "start", "end", "distance_m", "evidence"}
    if rows and not need <= set(rows[0]):
        sys.exit(f"{path}: columns {sorted(need - set(rows[0]))} missing")
    out = {}
    for i, r in enumerate(rows, start=2):
        if run_name is not None and r.get("run", run_name) != run_name:
            continue
        try:
            r["_m"] = float(r["distance_m"])
            r["_t0"] = utc_seconds(parse_iso(r["start"]))
            r["_t1"] = utc_seconds(parse_iso(r["end"]))
        except ValueError as e:
            sys.exit(f"{path}:{i}: {e}")
        out.setdefault((r.get("run", run_name), r["vehicle"]), []).append(r)
    return out


# --- comparison -----------------------------------------------------------------------------

def merged_stretches(rows, gap_s=1.0):
    """Charged rows merged into stretches contiguous in time (a band or evidence change splits rows)."""
    out = []
    for t0, t1 in sorted((r["_t0"], r["_t1"]) for r in rows):
        if out and t0 <= out[-1][1] + gap_s:
            out[-1][1] = max(out[-1][1], t1)
        else:
            out.append([t0, t1])
    return out


def compare(runs, charges_of, zone_ids, merge):
    """Per (run, vehicle, zone) records and the fleet's summary."""
    recs, unknown = [], {}
    for run_name, (truth, *_rest) in runs.items():
        rows_run = charges_of(run_name)
        for (rn, v), rows in rows_run.items():
            if v not in truth:
                unknown[f"{rn}/{v}"] = "vehicle not in the fleet"
            for r in rows:
                if not merge and r["zone"] not in zone_ids:
                    unknown[f"{rn}/{v}/{r['zone']}"] = "zone not in the zones file"
        for v, zs in sorted(truth.items()):
            rows = rows_run.get((run_name, v), [])
            trips = sorted({r["trip"] for r in rows})
            for zid in zone_ids:
                metres, iv = zs[zid]
                mine = [r for r in rows if merge or r["zone"] == zid]
                charged = sum(r["_m"] for r in mine)
                by_ev = {}
                for r in mine:
                    by_ev[r["evidence"]] = by_ev.get(r["evidence"], 0.0) + r["_m"]
                stretches = merged_stretches(mine)
                matched, dstart, dend = 0, [], []
                for t0, t1, _m in iv:
                    over = [s for s in stretches if s[0] <= t1 and s[1] >= t0]
                    if over:
                        matched += 1
                        dstart.append(abs(over[0][0] - t0))
                        dend.append(abs(over[-1][1] - t1))
                phantom = sum(1 for s in stretches if not any(s[0] <= t1 and s[1] >= t0 for t0, t1, _m in iv))
                recs.append({
                    "run": run_name, "vehicle": v, "zone": zid, "trips": trips,
                    "truth_m": metres, "charged_m": charged, "by_evidence": by_ev,
                    "entered": metres > 0.0, "charged": bool(mine),
                    "entries": len(iv), "stretches": len(stretches), "entries_matched": matched,
                    "phantom_stretches": phantom, "dstart_s": dstart, "dend_s": dend,
                    "rel_err": abs(charged - metres) / metres if metres > 0 else None,
                })
    return recs, unknown


def summary(recs):
    ent = [r for r in recs if r["entered"]]
    big = [r for r in ent if r["truth_m"] >= SMALL_INSIDE_M]
    small = [r for r in ent if r["truth_m"] < SMALL_INSIDE_M]
    false = [r for r in recs if not r["entered"] and r["charged"]]
    missed = [r for r in ent if not r["charged"]]
    ev = {}
    for r in recs:
        for k, m in r["by_evidence"].items():
            ev[k] = ev.get(k, 0.0) + m
    errs = lambda rs: [r["rel_err"] for r in rs]
    return {
        "vehicle_zones": len(recs), "entered": len(ent), "not_entered": len(recs) - len(ent),
        "entered_ge_50m": len(big), "entered_lt_50m": len(small),
        "rel_err_p50": pct(errs(ent), 50), "rel_err_p95": pct(errs(ent), 95),
        "rel_err_max": max(errs(ent), default=float("nan")),
        "rel_err_ge_50m_p50": pct(errs(big), 50), "rel_err_ge_50m_p95": pct(errs(big), 95),
        "rel_err_ge_50m_max": max(errs(big), default=float("nan")),
        "within_1pct": sum(1 for r in ent if r["rel_err"] <= 0.01),
        "small_abs_err_m": [round(abs(r["charged_m"] - r["truth_m"]), 2) for r in small],
        "false_charges": len(false), "false_charged_m": sum(r["charged_m"] for r in false),
        "missed": len(missed), "missed_truth_m": sum(r["truth_m"] for r in missed),
        "truth_m": sum(r["truth_m"] for r in ent), "charged_m": sum(r["charged_m"] for r in recs),
        "charged_m_by_evidence": ev,
        "entries": sum(r["entries"] for r in recs),
        "entries_matched": sum(r["entries_matched"] for r in recs),
        "charged_stretches": sum(r["stretches"] for r in recs),
        "phantom_stretches": sum(r["phantom_stretches"] for r in recs),
        "dstart_p95_s": pct([d for r in recs for d in r["dstart_s"]], 95),
        "dend_p95_s": pct([d for r in recs for d in r["dend_s"]], 95),
        "false_list": [f"{r['run']}/{r['vehicle']} {r['charged_m']:.1f} m" for r in false],
        "missed_list": [f"{r['run']}/{r['vehicle']} {r['truth_m']:.1f} m" for r in missed],
    }


def markdown(results, fleet, source):
    f = lambda x, d=2: "n/a" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{d}f}"
    lines = [f"Fleet: {fleet['vehicles']} vehicles ({fleet['by_fleet']}), "
             f"{fleet['entered']} entered the zone, {fleet['not_entered']} did not; "
             f"charges: {source}.", "",
             "| config | vehicle-zones | entered (≥ 50 m) | rel. err p50 | p95 | max | p95 (≥ 50 m) | "
             "within 1 % | false charges | missed | entries matched | phantom stretches | "
             "start/end p95 |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in results.items():
        lines.append(
            f"| {name} | {s['vehicle_zones']} | {s['entered']} ({s['entered_ge_50m']}) | "
            f"{f(100 * s['rel_err_p50'], 3)} % | {f(100 * s['rel_err_p95'], 3)} % | "
            f"{f(100 * s['rel_err_max'], 3)} % | {f(100 * s['rel_err_ge_50m_p95'], 3)} % | "
            f"{s['within_1pct']}/{s['entered']} | {s['false_charges']} ({f(s['false_charged_m'], 1)} m) | "
            f"{s['missed']} ({f(s['missed_truth_m'], 1)} m) | {s['entries_matched']}/{s['entries']} | "
            f"{s['phantom_stretches']} | {f(s['dstart_p95_s'], 1)} / {f(s['dend_p95_s'], 1)} s |")
    lines.append("")
    for name, s in results.items():
        ev = ", ".join(f"{k} {v:.1f} m" for k, v in sorted(s["charged_m_by_evidence"].items())) or "none"
        lines.append(f"- {name}: truth {s['truth_m']:.1f} m inside, charged {s['charged_m']:.1f} m "
                     f"(by evidence: {ev}); vehicles < 50 m inside: {s['entered_lt_50m']}, "
                     f"|error| {s['small_abs_err_m']} m")
        if s["false_list"]:
            lines.append(f"  - false charges: {', '.join(s['false_list'])}")
        if s["missed_list"]:
            lines.append(f"  - missed: {', '.join(s['missed_list'])}")
    return "\n".join(lines)


# --- self-test ------------------------------------------------------------------------------

def self_test(zones_path):
    fails = []

    def check(name, got, want, tol):
        ok = abs(got - want) <= tol
        print(f"  {'ok  ' if ok else 'FAIL'} {name}: {got:.9g} (expected {want:.9g} ± {tol:g})")
        if not ok:
            fails.append(name)

    print("oracle self-test")
    sq = [(0, 0), (100, 0), (100, 100), (0, 100), (0, 0)]
    hole = [(40, 40), (40, 60), (60, 60), (60, 40), (40, 40)]
    z = PlanarZone("sq", "", [[sq, hole]])
    check("square with hole: area", z.area_m2(), 100 * 100 - 20 * 20, 1e-9)
    iv = z.clip([(-50, 50), (150, 50)])
    check("straight path through the hole: inside m", sum(b - a for a, b in iv), 80.0, 1e-9)
    check("straight path through the hole: entries", len(iv), 2, 0)
    check("  first entry at", iv[0][0], 50.0, 1e-9)
    check("  second exit at", iv[1][1], 150.0, 1e-9)
    iv = z.clip([(-10, -10), (30, 30), (110, 110)])
    check("diagonal through the hole (2 edges)", sum(b - a for a, b in iv), 80 * math.sqrt(2), 1e-9)
    check("path outside: inside m", sum(b - a for a, b in z.clip([(-10, -5), (200, -5)])), 0.0, 0)
    check("along the outer edge (boundary = inside)", sum(b - a for a, b in z.clip([(-10, 0), (110, 0)])),
          100.0, 1e-9)
    check("through a vertex only", sum(b - a for a, b in z.clip([(-10, 10), (10, -10)])), 0.0, 1e-9)
    check("starting inside, leaving", sum(b - a for a, b in z.clip([(20, 20), (20, -30)])), 20.0, 1e-9)
    two = PlanarZone("two", "", [[sq], [[(200, 0), (300, 0), (300, 100), (200, 100), (200, 0)]]])
    check("two separate areas (union)", sum(b - a for a, b in two.clip([(-10, 50), (350, 50)])), 200.0, 1e-9)
    # a time-stamped path: entry and exit times interpolated along it
    m, ivt = clip_truth(z, [(-50, 20, 0.0), (50, 20, 10.0), (150, 20, 20.0)])
    check("timed path: inside m", m, 100.0, 1e-9)
    check("timed path: entry time", ivt[0][0], 5.0, 1e-9)
    check("timed path: exit time", ivt[0][1], 15.0, 1e-9)
    check("timed path: stretch m", ivt[0][2], 100.0, 1e-9)
    # the network: lateral removed on the right normal; oneway respected by Dijkstra
    f0 = Frame(0.0, 51.5)
    deg = lambda x, y: [x / f0.kx, 51.5 + y / f0.ky]
    sq_road = [(0, 0), (100, 0), (100, 100), (0, 100)]  # a one-way loop, anticlockwise
    feats = [{"geometry": {"coordinates": [deg(*sq_road[i]), deg(*sq_road[(i + 1) % 4])]},
              "properties": {"id": f"w:{i}", "oneway": True}} for i in range(4)]
    feats.append({"geometry": {"coordinates": [deg(100, 100), deg(200, 100)]},
                  "properties": {"id": "x:0", "oneway": False}})
    roads = Roads(frame=f0, features=feats)
    s, off = roads.centre("w:1", (103.0, 40.0), 3.0)  # w:1 runs north at x = 100: right = east
    check("lateral removed (right of travel = +)", s, 40.0, 1e-6)
    check("  centre-line offset", off, 0.0, 1e-6)
    pts, kind = roads.step("w:3", 50.0, "w:1", 50.0)  # w:3 runs south along x = 0
    length = sum(math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1))
    check("one-way loop w:3 -> w:1 goes round via w:0", length, 50 + 100 + 50, 1e-6)
    print(f"       (step kind: {kind})")
    pts, kind = roads.step("w:1", 50.0, "w:2", 30.0)
    check("adjacent segments through their node", sum(math.dist(pts[i], pts[i + 1])
                                                       for i in range(len(pts) - 1)), 50 + 30, 1e-6)
    pts, kind = roads.step("x:0", 60.0, "w:0", 20.0)  # two-way x:0 back to the loop, then round
    check("two-way then one-way: shortest legal path", sum(math.dist(pts[i], pts[i + 1])
                                                           for i in range(len(pts) - 1)),
          60 + 100 + 100 + 20, 1e-6)
    # projection error: local plane vs ECEF chords (at this scale the chord is the geodesic to 1e-9)
    fr = Frame(-0.105, 51.496)
    worst = 0.0
    for dlon, dlat in [(0.01, 0.0), (0.0, 0.01), (0.01, 0.01), (-0.015, 0.005), (0.07, 0.04)]:
        p, q = (-0.105, 51.496), (-0.105 + dlon, 51.496 + dlat)
        d_en = math.dist(fr.en(*p), fr.en(*q))
        d_ecef = math.dist(Frame.ecef(*p), Frame.ecef(*q))
        rel = abs(d_en - d_ecef) / d_ecef
        print(f"       projection: {d_ecef:8.1f} m from the origin: relative error {rel:.2e}")
        if d_ecef < 2000:
            worst = max(worst, rel)
    check("projection relative error within 2 km", worst, 0.0, 2e-4)
    # the CCZ file: geometry, holes or separate areas
    zs = load_zones(zones_path, fr)
    for zz in zs:
        print(f"       zone {zz.id} ({zz.name}): {len(zz.polygons)} polygon(s), "
              f"{sum(len(p) - 1 for p in zz.polygons)} hole(s), area {zz.area_m2() / 1e6:.4f} km^2")
    rel = ring_relations(zs)
    print("       outer rings inside other outer rings: " + ("; ".join(rel) if rel else "none"))
    union = load_zones(zones_path, fr, merge=True)[0]
    check("CCZ area (TfL: about 21 km^2)", union.area_m2() / 1e6, 21.0, 1.0)
    print("self-test: " + ("all passed" if not fails else f"{len(fails)} FAILED: {', '.join(fails)}"))
    return not fails


# --- main -----------------------------------------------------------------------------------

def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("bin", nargs="?")
    p.add_argument("data", nargs="?")
    p.add_argument("out", nargs="?")
    p.add_argument("--seeds", default=SEEDS)
    p.add_argument("--vehicles", type=int, default=20, help="random-route vehicles per seed")
    p.add_argument("--duration", type=int, default=600, help="random fleet duration [s]")
    p.add_argument("--outside-vehicles", type=int, default=3, help="per seed, on OUTSIDE_ROUTE")
    p.add_argument("--boundary-vehicles", type=int, default=2, help="per seed, on BOUNDARY_ROUTE")
    p.add_argument("--crossing-vehicles", type=int, default=3, help="per seed, on CROSSING_ROUTE")
    p.add_argument("--zones", help=f"zones GeoJSON (default DATA_DIR/{ZONES})")
    p.add_argument("--tariffs", help=f"tariff JSON (default REPO/{TARIFFS})")
    p.add_argument("--configs", default=",".join(CONFIGS))
    p.add_argument("--jobs", type=int, default=1, help="simulations / solves in parallel")
    p.add_argument("--merge-zones", action="store_true", help="one zone: the union of all features")
    p.add_argument("--charges", help="compare this charges.csv (a `run` column selects the run) "
                   "instead of running solve")
    p.add_argument("--write-truth-charges", metavar="FILE",
                   help="write the oracle's own charges.csv (to develop the comparison) and stop")
    p.add_argument("--json")
    p.add_argument("--md")
    p.add_argument("--self-test", action="store_true")
    a = p.parse_args()
    repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    if a.self_test:
        zones = a.zones or os.path.join(a.data or os.path.join(repo, "tests", "data"), ZONES)
        if not os.path.exists(zones):
            zones = "/work/shared/data/" + ZONES
        sys.exit(0 if self_test(zones) else 1)
    if not (a.bin and a.data and a.out):
        p.error("BIN_DIR DATA_DIR OUT_DIR are required")
    a.seeds = [int(s) for s in a.seeds.split(",")]
    a.zones = a.zones or os.path.join(a.data, ZONES)
    a.tariffs = a.tariffs or os.path.join(repo, TARIFFS)
    if not os.path.exists(a.zones):
        sys.exit(f"zones file {a.zones} not found (--zones PATH)")
    configs = a.configs.split(",")
    for c in configs:
        if c not in CONFIGS:
            sys.exit(f"unknown config {c}: one of {', '.join(CONFIGS)}")
    os.makedirs(a.out, exist_ok=True)

    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        sims = list(ex.map(lambda f: (f[0], simulate(a, *f)), fleets(a)))
    for name, (_, secs) in sims:
        if secs is not None:
            log(f"simulated {name} in {secs:.1f} s")
    runs, by_fleet, step_stats = {}, {}, {}
    for name, (run_dir, _) in sims:
        truth, stats, lengths, planar = truth_of_run(run_dir, a.zones, a.merge_zones)
        runs[name] = (truth, stats, lengths, run_dir)
        by_fleet[name.split("-s")[0]] = by_fleet.get(name.split("-s")[0], 0) + len(truth)
        for k, v in stats.items():
            step_stats[k] = max(step_stats.get(k, 0), v) if k.startswith("max") else step_stats.get(k, 0) + v
    zone_ids = [z.id for z in planar]
    entered = sum(1 for t, *_ in runs.values() for v in t.values()
                  if any(v[z][0] > 0 for z in zone_ids))
    nveh = sum(len(t) for t, *_ in runs.values())
    fleet = {"vehicles": nveh, "by_fleet": ", ".join(f"{k} {n}" for k, n in by_fleet.items()),
             "entered": entered, "not_entered": nveh - entered, "steps": step_stats,
             "seeds": a.seeds, "zones": zone_ids}
    log(f"fleet: {nveh} vehicles ({fleet['by_fleet']}); entered a zone: {entered}; "
        f"truth steps: {step_stats}")
    for name, (truth, _s, lengths, _d) in runs.items():
        for v in sorted(truth):
            inside = ", ".join(f"{z} {truth[v][z][0]:.1f} m/{len(truth[v][z][1])} entries"
                               for z in zone_ids if truth[v][z][0] > 0)
            log(f"  {name}/{v}: path {lengths[v]:.1f} m; inside: {inside or 'none'}")
    if a.write_truth_charges:
        write_truth_charges(a.write_truth_charges, runs)
        log(f"wrote the oracle's charges to {a.write_truth_charges} (not the system's)")
        return

    results, records = {}, {}
    if a.charges:
        source = f"file {a.charges}"
        rows = read_charges(a.charges)
        per_run = lambda rn: {k: v for k, v in rows.items() if k[0] in (rn, None)}
        fixed = {k: v for k, v in rows.items()}
        if any(k[0] is None for k in fixed) and len(runs) > 1:
            sys.exit(f"{a.charges} has no `run` column but the fleet has {len(runs)} runs: "
                     "give one run (--seeds S --outside-vehicles 0 --boundary-vehicles 0 --crossing-vehicles 0) or add `run`")
        recs, unknown = compare(runs, lambda rn: {(rn, k[1]): v for k, v in per_run(rn).items()},
                                zone_ids, a.merge_zones)
        results["file"], records["file"] = summary(recs), recs
        if unknown:
            log(f"charges not in the fleet: {unknown}")
    else:
        source = f"`urbantoll solve` ({a.bin})"
        sections = derived_sections(a) if any("@sections" in CONFIGS[c] for c in configs) else None
        for c in configs:
            with ThreadPoolExecutor(max_workers=a.jobs) as ex:
                paths = dict(zip(runs, ex.map(lambda rn: solve_run(a, runs[rn][3], c, sections), runs)))
            recs, unknown = compare(runs, lambda rn: read_charges(paths[rn], rn), zone_ids, a.merge_zones)
            if unknown:
                log(f"{c}: charges not in the fleet: {unknown}")
            results[c], records[c] = summary(recs), recs
    md = markdown(results, fleet, source)
    print(md)
    if a.md:
        open(a.md, "w").write(md + "\n")
    if a.json:
        json.dump({"fleet": fleet, "source": source, "results": results, "records": records},
                  open(a.json, "w"), indent=1, default=str)


if __name__ == "__main__":
    main()
