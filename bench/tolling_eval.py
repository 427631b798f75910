#!/usr/bin/env python3
"""Distance-based charging and route evaluation (issues 12 and 17, docs/results/tolling.md): simulated
fleets drive city networks across a charging zone; `urbantoll solve` charges them (and writes its
decoded route); two map-matching baselines run on the same fixes; the charged metres per vehicle and
zone and the route are compared with an independent truth oracle, per city, seed and configuration.

Usage: bench/tolling_eval.py BIN_DIR DATA_DIR OUT_DIR [--cities london,berlin,manhattan,grands-boulevards]
       [--shared DIR] [--seeds 101,102,103] [--vehicles 20] [--duration 600]
       [--city-vehicles CITY=N,...] [--city-duration CITY=S,...]
       [--outside-vehicles 3] [--boundary-vehicles 2] [--crossing-vehicles 3] [--zones PATH]
       [--tariffs PATH] [--configs track,track/measured,track+trench,track+trench/measured,nearest,hmm]
       [--jobs 1] [--solve-tag TAG] [--baseline-max-gap 10] [--baseline-break-unmatched]
       [--json FILE] [--md FILE] [--charges FILE] [--write-truth-charges FILE] [--merge-zones]
       [--self-test]
Python 3 standard library only. DATA_DIR is tests/data.

Cities (--cities, default london):
  london             tests/data/osm-london-st-georges, the real Congestion Charge Zone (--zones),
                     random vehicles plus the outside / boundary / crossing fleets below
  berlin             tests/data/osm-berlin-neukoelln/*.osm
  manhattan          SHARED/maps/osm-manhattan-midtown/midtown_manhattan.osm (SHARED = --shared,
                     default ../shared/data beside the repository; skipped with a message if absent)
  grands-boulevards  the simulator's synthetic scene (`sim --scene`); its map is each run's
                     roads.geojson, its true Urban Trench sections the run's sections.geojson
Outside London there is no real zone and no special fleet (random vehicles only). A zone is drawn
over the network (draw_zone): an irregular convex hexagon centred on the length-weighted centroid
of the roads, in their principal axes, scaled so that ZONE_ROAD_FRACTION (half) of the road length
lies inside; written as OUT_DIR/<city>-zone.geojson (property id `<city>-zone`) and used by both the
oracle and solve's --zones, with OUT_DIR/<city>-tariff.json, the example tariff with its zone renamed.
Run folders: London OUT_DIR/<fleet>-s<seed> (as before), others OUT_DIR/<city>-s<seed>; the system's
and the baselines' outputs OUT_DIR/solve[-TAG]/<config>/<run>/; sim times OUT_DIR/sim-seconds.json.
A cached run made with other vehicles / duration / seed stops the script (delete it to redo).

Configurations (--configs): the system, `urbantoll solve --obs RUN --roads MAP --zones --tariffs
--charges [--route]` with the flags of CONFIGS (track+trench: sections from `trench derive`, the
scene's true sections for grands-boulevards); the baselines `nearest` and `hmm`: `solve --mode
track` WITHOUT the map (plain fixes, OUT_DIR/solve/plain-track/<run>/), `roads match --method M` on
each vehicle's fixes, the per-fix matches (segment, along) joined into a route exactly as the
oracle joins truth positions (Roads.step_pieces), the chain broken after more than
--baseline-max-gap s without a matched fix (unmatched fixes in between are skipped; with
--baseline-break-unmatched each breaks it) or where no path lies within the HMM's plausibility
bound (30 m/s * dt + 60 m). A baseline's charged distance is its route clipped to the zone with
the oracle's clip (distance only: no tariff, no evidence policy).

Route metrics (per vehicle, summed over vehicles: length-weighted). A route is a list of pieces
(segment, from_along_m, to_along_m) in driving order, along measured from the segment's from end
(to < from: driven against it). The truth route is the road the simulator drove: the run's
route.csv (`urbantoll sim`, docs/sim.md: vehicle,segment,from_along_m,to_along_m,start_week,start_tow,
end_week,end_tow, at the traffic model's own resolution, exact starts, U-turns and parked ends;
along positions rescaled by roads.geojson's length_m to this network's arc length), or for older
runs without it the oracle's truth path (below) as pieces, reconstructed from truth.csv; the
report says which (`truth route:`) and, for route.csv runs, how far the two lengths per vehicle
differ (max relative difference). The charged-distance truth is the clipped truth path in either
case. The system's is `solve --route FILE` (columns vehicle,trip,segment,from_along_m,to_along_m,start_ns,
end_ns,evidence; a solve without --route gives n/a), a baseline's its joined matches.
  Per key (segment, direction of travel) the pieces' along intervals are united: a stretch driven
  twice in the same direction (a loop driven twice) counts its length once per direction, and
  truth_m / decoded_m are these union lengths. common_m = the length of the intersection of the two
  unions, summed over keys.
  recall     common_m / truth_m: how much of the driven road the route recovers
  precision  common_m / decoded_m: how much of the route lies on the driven road
  (…_any_direction in the JSON: the same with the segment alone as key. The unions do not see a
  stretch decoded twice, e.g. along-track jitter driven back and forth: the charged distance does,
  and decoded_driven_over_truth_driven in the JSON, every metre counted as often as driven, too.)
  wrong junctions/km  a transition is a pair of consecutive pieces on different segments that join
             (the first's end point within JOIN_TOL_M = 1 m of the second's start point; a jump
             across a gap is none; pieces shorter than 1e-6 m are skipped). A decoded transition
             (a, b) is a wrong junction decision when the truth left segment a at least once and
             never into b (b not in the truth's transitions out of a); transitions out of segments
             the truth never left are counted apart (off_route_transitions, JSON). Per km of the
             truth driven (every metre as often as driven). wrong_reversals (JSON, and the notes
             under each city) is the part of them going back through the node the truth came
             through ((b, a) a truth transition): along-track noise across a node, not a wrong turn.

Targets (issue 12): over >= 50 vehicles on held-out seeds, the charged distance within 1 % of the
truth per trip (p95), no trip charged for a zone it did not enter, none missed.

London fleet, per seed (seeds 101-103 are used by no test and no other evaluation):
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
  mean signed err  mean over the vehicles that entered of (charged - truth) / truth (< 0: under-
            billed); total_bias (JSON) = (sum charged - sum truth) / sum truth over them
The table (--md, stdout; rows in the JSON's `table`): a row per city x seed x configuration and an
`all` row per city and configuration (London's seed rows hold all its fleets of that seed), with
vehicles entered, |rel err| p50 / p95 / max, within 1 %, false charges, missed, mean signed error,
route recall, precision and wrong junctions/km; then per city the detailed table over all seeds.
Zones are the features of the zones file (id: property id, else zone, else name, else
as libtolling reads them: a file without ids is one zone named after its stem); --merge-zones compares the union of all features instead.
"""
import argparse
import csv
import datetime
import glob
import heapq
import json
import math
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import threading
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
    # The route decoder on map-aided fixes (by default, --map-aid auto, charging reads fixes made
    # without the map and the roads serve the route decoder only).
    "track/aided": ["--mode", "track", "--map-aid", "on"],
    # The charged path before the route decoder: the map-aided fixes' own segments joined fix to
    # fix (issue 12's charging).
    "track/steps": ["--mode", "track", "--map-aid", "on", "--charge-path", "fix_steps"],
}
# Baselines (docs/map-matching-baselines.md): `urbantoll roads match --method M` on the fixes of
# `solve --mode track` without the map, joined into a route as the oracle joins truth positions.
BASELINES = ("nearest", "hmm")
DEFAULT_CONFIGS = list(CONFIGS) + list(BASELINES)
# Cities: (kind, path, base): base `data` = DATA_DIR, `shared` = --shared; a scene: its name
CITIES = {
    "london": ("osm", CITY, "data"),
    "berlin": ("osm", "osm-berlin-neukoelln/*.osm", "data"),
    "manhattan": ("osm", "maps/osm-manhattan-midtown/midtown_manhattan.osm", "shared"),
    "grands-boulevards": ("scene", "grands-boulevards", None),
}
# The drawn zone of a city without a real one: an irregular hexagon in the network's principal
# axes (angles in degrees from the major axis, radii relative), scaled to hold this share of the
# network's road length
HEX_ANGLES = (8.0, 67.0, 121.0, 186.0, 242.0, 303.0)
HEX_RADII = (1.00, 0.84, 1.10, 0.92, 1.06, 0.80)
ZONE_ROAD_FRACTION = 0.5
BASELINE_MAX_GAP_S = 10.0  # the HMM's max_gap_s: beyond it the vehicle may have gone anywhere
BASELINE_SPEED_MPS, BASELINE_SLACK_M = 30.0, 60.0  # the HMM's plausibility bound on a step
MIN_PIECE_M = 1e-6  # route pieces shorter than this are ignored (a position exactly at a node)
JOIN_TOL_M = 1.0  # consecutive route pieces closer than this join (else a gap: no junction)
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

    def lonlat(self, x, y):
        """Inverse of en (exact: the frame is linear in lon/lat)."""
        return (self.lon0 + x / self.kx, self.lat0 + y / self.ky)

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
        self.segs, self.ends, self.oneway, self.cum, self.map_len = {}, {}, {}, {}, {}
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
            if f["properties"].get("length_m"):
                self.map_len[sid] = float(f["properties"]["length_m"])  # the writer's (simulator's) metres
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

    def dijkstra(self, src, dst, limit=math.inf):
        """Shortest directed path src -> dst: (length, [segment, ...]) or None (none within limit)."""
        dist, prev, heap = {src: 0.0}, {}, [(0.0, src)]
        while heap:
            d, u = heapq.heappop(heap)
            if d > limit:
                return None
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

    def step_pieces(self, sa, s_a, sb, s_b, limit=math.inf):
        """Network path from (segment sa, arc s_a) to (sb, s_b) as pieces [(segment, from_arc,
        to_arc), ...] in driving order (to < from: driven against the segment): (pieces, kind).
        Same segment: along it; segments sharing a node: through it (the cheaper node); else the
        shortest path with the one-way rules (kind `shortest`), None (`unconnected`) when there is
        none, or none whose length is within `limit` (the baselines' plausibility bound)."""
        if sa == sb:
            return [(sa, s_a, s_b)], "same"
        shared = set(self.ends[sa]) & set(self.ends[sb])
        if shared:
            best = None
            for n in shared:
                ia, ib = self.ends[sa].index(n), self.ends[sb].index(n)
                ea = self.length(sa) if ia == 1 else 0.0
                eb = self.length(sb) if ib == 1 else 0.0
                cost = abs(ea - s_a) + abs(eb - s_b)
                if best is None or cost < best[0]:
                    best = (cost, [(sa, s_a, ea), (sb, eb, s_b)])
            return best[1], "adjacent"
        best = None
        exits = [1] if self.oneway[sa] else [0, 1]
        entries = [0] if self.oneway[sb] else [0, 1]
        for ia in exits:
            ea = self.length(sa) if ia == 1 else 0.0
            for ib in entries:
                eb = self.length(sb) if ib == 1 else 0.0
                r = self.dijkstra(self.ends[sa][ia], self.ends[sb][ib], limit)
                if r is None:
                    continue
                cost = abs(ea - s_a) + r[0] + abs(eb - s_b)
                if cost <= limit and (best is None or cost < best[0]):
                    best = (cost, ia, ib, r[1])
        if best is None:
            return None, "unconnected"
        _, ia, ib, path = best
        ea = self.length(sa) if ia == 1 else 0.0
        eb = self.length(sb) if ib == 1 else 0.0
        pieces = [(sa, s_a, ea)]
        node = self.ends[sa][ia]
        for sid in path:
            rev = self.ends[sid][0] != node
            pieces.append((sid, self.length(sid), 0.0) if rev else (sid, 0.0, self.length(sid)))
            node = self.ends[sid][0 if rev else 1]
        pieces.append((sb, eb, s_b))
        return pieces, "shortest"

    def pieces_points(self, pieces):
        """The polyline of consecutive pieces (each piece's first point dropped after the first)."""
        pts = []
        for k, (sid, s0, s1) in enumerate(pieces):
            pts += self.along(sid, s0, s1)[(1 if k else 0):]
        return pts

    def step(self, sa, s_a, sb, s_b):
        """Network path from (segment sa, arc s_a) to (sb, s_b): (points, kind)."""
        pieces, kind = self.step_pieces(sa, s_a, sb, s_b)
        return (None if pieces is None else self.pieces_points(pieces)), kind


def truth_path(roads, rows, stats, pieces_out=None):
    """The vehicle's centre-line path: list of (x, y, t_utc_s), t interpolated in arc length.
    pieces_out (a list) receives the same path as timed pieces (segment, from_arc, to_arc, t0, t1)
    in driving order: the truth route of the route metrics (a step with no network path, drawn as a
    straight line, adds no piece)."""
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
            pieces, kind = roads.step_pieces(prev[0], prev[1], sid, s)
            stats[kind] = stats.get(kind, 0) + 1
            if pieces is None:
                log(f"warning: vehicle {r['vehicle']}: no network path {prev[0]} -> {sid}: straight line")
                pts = [roads.point_at(prev[0], prev[1]), roads.point_at(sid, s)]
            else:
                pts = roads.pieces_points(pieces)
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
            if pieces is not None and pieces_out is not None:
                pieces_out.extend(timed_pieces(pieces, prev[2], t))
        prev = cur
    return path


SIM_ROUTE_COLUMNS = ("vehicle", "segment", "from_along_m", "to_along_m", "start_week", "start_tow",
                     "end_week", "end_tow")


def read_sim_route(path, roads):
    """The simulator's route.csv -> {vehicle: [(segment, from_arc, to_arc, t0_utc_s, t1_utc_s), ...]}
    in driving order, along positions moved onto this network's arc length (scaled by the
    segment's arc length / its length_m in roads.geojson, clamped to the segment); None when the
    file is not the simulator's (other columns)."""
    with open(path, newline="") as f:
        rd = csv.DictReader(f)
        if rd.fieldnames is None or not set(SIM_ROUTE_COLUMNS) <= set(rd.fieldnames):
            return None
        out = {}
        for i, r in enumerate(rd, start=2):
            sid = r["segment"]
            if sid not in roads.segs:
                sys.exit(f"{path}:{i}: segment {sid} not in roads.geojson")
            length = roads.length(sid)
            k = length / roads.map_len[sid] if roads.map_len.get(sid) else 1.0
            try:
                a = max(0.0, min(length, float(r["from_along_m"]) * k))
                b = max(0.0, min(length, float(r["to_along_m"]) * k))
                t0 = utc_seconds(gps_to_utc(int(r["start_week"]), float(r["start_tow"])))
                t1 = utc_seconds(gps_to_utc(int(r["end_week"]), float(r["end_tow"])))
            except ValueError as e:
                sys.exit(f"{path}:{i}: {e}")
            out.setdefault(r["vehicle"], []).append((sid, a, b, t0, t1))
    return out


def pieces_length(pieces):
    return sum(abs(p[2] - p[1]) for p in pieces)


def compare_route_lengths(sim, rec):
    """route.csv against the reconstruction from truth.csv, per vehicle in both: (max relative
    difference of their lengths, its vehicle, max absolute difference m, vehicles compared)."""
    worst, worst_v, worst_abs, n = 0.0, None, 0.0, 0
    for v in sorted(set(sim) & set(rec)):
        ls, lr = pieces_length(sim[v]), pieces_length(rec[v])
        d = abs(ls - lr)
        rel = d / lr if lr > 0 else (0.0 if d == 0 else math.inf)
        n += 1
        worst_abs = max(worst_abs, d)
        if worst_v is None or rel > worst:
            worst, worst_v = rel, v
    return worst, worst_v, worst_abs, n


def timed_pieces(pieces, t0, t1):
    """Pieces of one step with times linear in distance between the step's two epochs."""
    total = sum(abs(b - a) for _, a, b in pieces)
    out, acc = [], 0.0
    for sid, a, b in pieces:
        ta = t0 + (acc / total if total > 0 else 0.0) * (t1 - t0)
        acc += abs(b - a)
        tb = t0 + (acc / total if total > 0 else 1.0) * (t1 - t0)
        out.append((sid, a, b, ta, tb))
    return out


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


# --- cities and fleets ----------------------------------------------------------------------

def city_setup(a, name):
    """The city's simulator source and map: a dict, or None (with a message) when it is absent."""
    if name not in CITIES:
        sys.exit(f"unknown city {name}: one of {', '.join(CITIES)}")
    kind, rel, base = CITIES[name]
    c = {"name": name, "kind": kind}
    if kind == "scene":
        c.update(sim_args=["--scene", rel], map=None)  # the map: each run's roads.geojson
        return c
    root = a.data if base == "data" else a.shared
    pattern = os.path.join(root, rel)
    found = sorted(glob.glob(pattern))
    if not found:
        log(f"{name}: no map {pattern} (--shared DIR for the shared maps): city skipped")
        return None
    c.update(sim_args=["--city", found[0]], map=found[0])
    return c


def per_city(spec, city, default):
    """--city-vehicles / --city-duration: `city=N,city=N` overrides."""
    for item in filter(None, (spec or "").split(",")):
        k, _, v = item.partition("=")
        if k.strip() == city:
            return int(v)
    return default


def fleets(a, city="london"):
    """Runs of a city: dicts name, city, fleet, seed, vehicles, duration, route. London keeps its
    folder names (random-s101, outside-s101, ...; deploy/demo.sh and tests/cli/e2e_charges.sh rely
    on them) and its special fleets; other cities have random vehicles only (<city>-s<seed>)."""
    out = []
    vehicles = per_city(a.city_vehicles, city, a.vehicles)
    duration = per_city(a.city_duration, city, a.duration)
    for seed in a.seeds:
        if city != "london":
            out.append(dict(name=f"{city}-s{seed}", city=city, fleet="random", seed=seed,
                            vehicles=vehicles, duration=duration, route=None))
            continue
        out.append(dict(name=f"random-s{seed}", city=city, fleet="random", seed=seed,
                        vehicles=vehicles, duration=duration, route=None))
        for fleet, n, route in (("outside", a.outside_vehicles, OUTSIDE_ROUTE),
                                ("crossing", a.crossing_vehicles, CROSSING_ROUTE),
                                ("boundary", a.boundary_vehicles, BOUNDARY_ROUTE)):
            if n:
                out.append(dict(name=f"{fleet}-s{seed}", city=city, fleet=fleet, seed=seed,
                                vehicles=n, duration=OUTSIDE_DURATION_S, route=route))
    return [r for r in out if r["vehicles"] > 0]


def urbantoll(a):
    return os.path.join(a.bin, "urbantoll")


BUILDS = {}  # mtime of BIN_DIR/urbantoll -> calls: more than one = rebuilt during the evaluation
WAIT_BIN_S = 1800


def call(a, cmd):
    """subprocess.run, waiting (up to WAIT_BIN_S) while BIN_DIR/urbantoll is missing or being
    relinked (the build directory may be rebuilt under a long evaluation)."""
    waited = 0
    while waited <= WAIT_BIN_S:
        if not os.path.exists(cmd[0]):
            if waited % 300 == 0:
                log(f"waiting for {cmd[0]} (missing: being rebuilt?) {waited} s")
            time.sleep(10)
            waited += 10
            continue
        try:
            mtime = os.stat(cmd[0]).st_mtime
            r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        except OSError as e:  # ETXTBSY while relinked
            log(f"{cmd[0]}: {e}: retrying")
            time.sleep(10)
            waited += 10
            continue
        if r.returncode != 0 and (not os.path.exists(cmd[0]) or os.stat(cmd[0]).st_mtime != mtime):
            time.sleep(10)  # the binary went away or changed while it ran: run it again
            waited += 10
            continue
        BUILDS[mtime] = BUILDS.get(mtime, 0) + 1
        return r
    sys.exit(f"{cmd[0]} missing for {WAIT_BIN_S} s")


def run(cmd, what, a=None):
    r = call(a, cmd) if a is not None else subprocess.run(cmd, stdout=subprocess.PIPE,
                                                          stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{what} failed (exit {r.returncode}): {' '.join(cmd)}\n{r.stderr.strip()}")
    return r


def check_cached_sim(run_dir, spec):
    """A cached run must be the one asked for (vehicles, duration, seed): else stop, never mix."""
    path = os.path.join(run_dir, "scenario.json")
    try:
        sc = json.load(open(path))
    except (OSError, ValueError):
        return
    got = {"seed": sc.get("seed"), "duration": sc.get("duration", sc.get("duration_s")),
           "vehicles": len(sc["vehicles"]) if isinstance(sc.get("vehicles"), list) else
           len(sc.get("vehicle_ids", [])) or sc.get("vehicles")}
    want = {"seed": spec["seed"], "duration": spec["duration"], "vehicles": spec["vehicles"]}
    bad = {k: (got[k], want[k]) for k in want
           if got[k] is not None and not math.isclose(float(got[k]), float(want[k]))}
    if bad:
        sys.exit(f"cached run {run_dir} does not match this evaluation ({', '.join(f'{k}: cached {g}, asked {w}' for k, (g, w) in bad.items())}): "
                 "delete it or use another OUT_DIR")


def simulate(a, city, spec):
    """Simulated run, cached in OUT_DIR/<name>: (run_dir, seconds or None when cached)."""
    run_dir = os.path.join(a.out, spec["name"])
    if os.path.exists(os.path.join(run_dir, "truth.csv")):
        check_cached_sim(run_dir, spec)
        return run_dir, None
    tmp = run_dir + ".part"
    if os.path.exists(tmp):
        shutil.rmtree(tmp)
    cmd = [urbantoll(a), "sim", *city["sim_args"], "--nav", os.path.join(a.data, NAV), "--systems",
           "G", "--duration", str(spec["duration"]), "--vehicles", str(spec["vehicles"]), "--seed",
           str(spec["seed"]), "--start", START, "--out", tmp, "--quiet"]
    if spec["route"]:
        cmd += ["--route", spec["route"]]
    t0 = time.monotonic()
    run(cmd, "urbantoll sim", a)
    secs = time.monotonic() - t0
    os.replace(tmp, run_dir)
    return run_dir, secs


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def run_roads(run_dir):
    first = json.load(open(os.path.join(run_dir, "roads.geojson")))["features"][0]
    c0 = first["geometry"]["coordinates"][0]
    return Roads(os.path.join(run_dir, "roads.geojson"), Frame(c0[0], c0[1]))


def truth_of_run(run_dir, zones, merge, extra=None):
    """{vehicle: {zone_id: (metres, intervals)}}, step statistics, path lengths, the zones.
    extra (a dict) receives `roads` (the run's network), `pieces` ({vehicle: truth route}: the
    simulator's route.csv when the run has one, else reconstructed from truth.csv) and
    `truth_route` (which, and the length comparison of the two)."""
    roads = run_roads(run_dir)
    planar = load_zones(zones, roads.frame, merge)
    by_vehicle = {}
    for r in read_csv(os.path.join(run_dir, "truth.csv")):
        by_vehicle.setdefault(r["vehicle"], []).append(r)
    stats, truth, lengths, pieces = {}, {}, {}, {}
    for v, rows in sorted(by_vehicle.items()):
        rows.sort(key=lambda r: (int(r["week"]), float(r["tow"])))
        pieces[v] = []
        path = truth_path(roads, rows, stats, pieces[v])
        lengths[v] = sum(math.dist(path[i][:2], path[i + 1][:2]) for i in range(len(path) - 1))
        truth[v] = {z.id: clip_truth(z, path) for z in planar}
        truth[v]["_trip"] = iso(gps_to_utc(int(rows[0]["week"]), float(rows[0]["tow"])))
    route_path = os.path.join(run_dir, "route.csv")
    sim = read_sim_route(route_path, roads) if os.path.exists(route_path) else None
    name = os.path.basename(os.path.normpath(run_dir))
    if sim is None:
        source = {"source": "reconstructed from truth.csv", "vehicles": len(pieces)}
    else:
        worst, worst_v, worst_abs, n = compare_route_lengths(sim, pieces)
        missing = sorted(set(pieces) - set(sim))
        if missing:
            log(f"warning: {name}: route.csv lacks vehicles {missing}: their truth route is reconstructed")
        source = {"source": "simulator route.csv", "vehicles": len(pieces) - len(missing),
                  "reconstructed_vehicles": len(missing), "max_rel_length_diff": worst,
                  "max_rel_length_diff_vehicle": worst_v, "max_abs_length_diff_m": worst_abs}
        stats["max_route_csv_rel_length_diff"] = max(stats.get("max_route_csv_rel_length_diff", 0.0), worst)
        log(f"truth route of {name}: simulator route.csv ({n} vehicles); its length vs the reconstruction "
            f"from truth.csv: max relative difference {worst:.3g} ({worst_v}), max {worst_abs:.3f} m")
        for v in pieces:
            if v in sim:
                pieces[v] = sim[v]
    if sim is None:
        log(f"truth route of {name}: reconstructed from truth.csv (no simulator route.csv)")
    if extra is not None:
        extra.update(roads=roads, pieces=pieces, planar=planar, truth_route=source)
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


# --- drawn zones and per-city tariffs ---------------------------------------------------------

def road_samples(roads, step_m=2.0):
    """(point, weight m) at the middle of every <= step_m piece of every segment: the network's
    length distribution (deterministic: the roads file's order)."""
    out = []
    for sid in roads.segs:
        pts = roads.segs[sid]
        for i in range(len(pts) - 1):
            a, b = pts[i], pts[i + 1]
            length = math.dist(a, b)
            n = max(1, math.ceil(length / step_m))
            out += [(lerp(a, b, (k + 0.5) / n), length / n) for k in range(n)]
    return out


def convex_ccw(ring):
    """A closed ring is a strictly convex counter-clockwise polygon."""
    n = len(ring) - 1
    return n >= 3 and all(cross(sub(ring[(k + 1) % n], ring[k]), sub(ring[(k + 2) % n], ring[(k + 1) % n])) > 0
                          for k in range(n))


def draw_zone(roads, fraction=ZONE_ROAD_FRACTION):
    """A drawn charging zone over a network with no real one: an irregular convex hexagon centred
    on the length-weighted centroid of the roads, its axes along the principal axes of the road
    length (scaled by their standard deviations, so it follows an elongated network), vertex k at
    angle HEX_ANGLES[k] and relative radius HEX_RADII[k] (fixed: deterministic, not symmetric,
    edges in no street's direction by construction), scaled so that `fraction` of the network's
    road length lies inside: the road samples' gauge (the scale at which the hexagon reaches each
    sample: max over edges of n.(p - c) / h) taken at its length-weighted `fraction` quantile.
    Returns (ring in the frame, closed, counter-clockwise; info)."""
    samples = road_samples(roads)
    wsum = sum(w for _, w in samples)
    cx = sum(p[0] * w for p, w in samples) / wsum
    cy = sum(p[1] * w for p, w in samples) / wsum
    sxx = sum((p[0] - cx) ** 2 * w for p, w in samples) / wsum
    syy = sum((p[1] - cy) ** 2 * w for p, w in samples) / wsum
    sxy = sum((p[0] - cx) * (p[1] - cy) * w for p, w in samples) / wsum
    theta = 0.5 * math.atan2(2 * sxy, sxx - syy)
    half, mean = math.hypot(0.5 * (sxx - syy), sxy), 0.5 * (sxx + syy)
    su, sv = math.sqrt(max(mean + half, 1e-6)), math.sqrt(max(mean - half, 1e-6))
    u, v = (math.cos(theta), math.sin(theta)), (-math.sin(theta), math.cos(theta))
    unit = []
    for ang, rad in zip(HEX_ANGLES, HEX_RADII):
        a_u, a_v = rad * math.cos(math.radians(ang)) * su, rad * math.sin(math.radians(ang)) * sv
        unit.append((a_u * u[0] + a_v * v[0], a_u * u[1] + a_v * v[1]))  # relative to the centre
    edges = []
    for k in range(len(unit)):
        p, q = unit[k], unit[(k + 1) % len(unit)]
        d = sub(q, p)
        n = (d[1] / math.hypot(*d), -d[0] / math.hypot(*d))  # outward for a ccw ring
        edges.append((n, n[0] * p[0] + n[1] * p[1]))
    gauge = sorted((max((n[0] * (p[0] - cx) + n[1] * (p[1] - cy)) / h for n, h in edges), w)
                   for p, w in samples)
    acc, scale = 0.0, gauge[-1][0]
    for g, w in gauge:
        acc += w
        if acc >= fraction * wsum:
            scale = g
            break
    ring = [(cx + scale * x, cy + scale * y) for x, y in unit]
    ring.append(ring[0])
    return ring, {"centre_m": [cx, cy], "scale": scale, "axes_deg": math.degrees(theta),
                  "sigma_m": [su, sv], "road_m": wsum}


def road_fraction_inside(roads, zone):
    """Share of the network's length inside a PlanarZone (exact clip of every segment)."""
    total = inside = 0.0
    for sid, pts in roads.segs.items():
        total += roads.length(sid)
        inside += sum(b - a for a, b in zone.clip(pts))
    return inside / total if total > 0 else float("nan")


def write_drawn_zone(roads, zid, path):
    """Draw the zone over the network and write it as GeoJSON (WGS-84, property id = zid)."""
    ring, info = draw_zone(roads)
    zone = PlanarZone(zid, "", [[ring]])
    info.update(area_m2=zone.area_m2(), road_fraction=road_fraction_inside(roads, zone))
    coords = [list(roads.frame.lonlat(x, y)) for x, y in ring]
    coords[-1] = coords[0]
    doc = {"type": "FeatureCollection", "features": [{
        "type": "Feature",
        "properties": {"id": zid, "name": f"{zid} (drawn by bench/tolling_eval.py: no real zone)",
                       "drawn": {k: (round(v, 6) if isinstance(v, float) else
                                     [round(x, 6) for x in v] if isinstance(v, list) else v)
                                 for k, v in info.items()}},
        "geometry": {"type": "Polygon", "coordinates": [coords]}}]}
    tmp = path + ".part"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
    os.replace(tmp, path)
    return info


def write_city_tariff(src, zid, path):
    """The example tariff with its (first) zone renamed to zid; other zones dropped."""
    t = json.load(open(src))
    zones = t.get("zones") or {}
    if not zones:
        sys.exit(f"{src}: no zones in the tariff")
    first = next(iter(zones))
    rules = dict(zones[first])
    rules["name"] = f"{zid} (drawn zone; rules of {first})"
    t["zones"] = {zid: rules}
    t["description"] = (f"bench/tolling_eval.py: {os.path.basename(src)} with zone {first} renamed "
                        f"{zid}. " + str(t.get("description", "")))
    with open(path + ".part", "w") as f:
        json.dump(t, f, indent=1)
    os.replace(path + ".part", path)


def city_zone(a, city, first_run_dir):
    """(zones file, tariff file, info) for a city: London's real zone, else one drawn over it."""
    if city["name"] == "london":
        return a.zones, a.tariffs, {"zone": "real (" + os.path.basename(a.zones) + ")"}
    zid = f"{city['name']}-zone"
    zpath = os.path.join(a.out, f"{zid}.geojson")
    tpath = os.path.join(a.out, f"{city['name']}-tariff.json")
    if not os.path.exists(zpath):
        info = write_drawn_zone(run_roads(first_run_dir), zid, zpath)
        log(f"{city['name']}: drew {zid}: {info['area_m2'] / 1e6:.3f} km^2, "
            f"{100 * info['road_fraction']:.1f} % of {info['road_m'] / 1000:.2f} km of road inside; wrote {zpath}")
    else:
        info = json.load(open(zpath))["features"][0]["properties"].get("drawn", {})
    if not os.path.exists(tpath):
        write_city_tariff(a.tariffs, zid, tpath)
    return zpath, tpath, info


# --- the system -----------------------------------------------------------------------------

def solve_dir(a):
    return os.path.join(a.out, "solve" + (f"-{a.solve_tag}" if a.solve_tag else ""))


_ROUTE_OPTION, _ROUTE_LOCK = {}, threading.Lock()


def solve_has_route(a):
    """Does this `urbantoll solve` take --route FILE (the decoded route, issue 17)?"""
    with _ROUTE_LOCK:
        if "v" not in _ROUTE_OPTION:
            r = call(a, [urbantoll(a), "solve", "--help"])
            _ROUTE_OPTION["v"] = re.search(r"(^|[\s,])--route\b", r.stdout + r.stderr, re.M) is not None
            log(f"urbantoll solve --route: {'available' if _ROUTE_OPTION['v'] else 'not in this build (route columns n/a)'}")
        return _ROUTE_OPTION["v"]


def solve_run(a, city, spec, run_dir, config, sections, zones, tariffs):
    """The system's charges (and decoded route when solve has --route): (charges, route or None)."""
    out = os.path.join(solve_dir(a), config.replace("+", "_").replace("/", "-"), spec["name"])
    charges, route = os.path.join(out, "charges.csv"), os.path.join(out, "route.csv")
    if os.path.exists(charges):  # cached: never solved again (delete it, or --solve-tag)
        if not os.path.exists(route) and solve_has_route(a):
            log(f"{config}/{spec['name']}: cached solve {out} has no route.csv (an older build): route n/a; "
                "delete it or use --solve-tag for this build")
        return charges, (route if os.path.exists(route) else None)
    want_route = solve_has_route(a)
    os.makedirs(out, exist_ok=True)
    flags = [sections if f == "@sections" else f for f in CONFIGS[config]]
    roads = city["map"] or os.path.join(run_dir, "roads.geojson")
    cmd = [urbantoll(a), "solve", "--obs", run_dir, "--nav", os.path.join(a.data, NAV),
           "--systems", "G", "--roads", roads, *flags, "--zones", zones,
           "--tariffs", tariffs, "--charges", charges + ".part", "--out",
           os.path.join(out, "fixes.csv"), "--quiet"]
    if want_route:
        cmd += ["--route", route + ".part"]
    t0 = time.monotonic()
    r = call(a, cmd)
    if r.returncode != 0 and want_route and "--route" in r.stderr:
        log(f"solve refused --route ({r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ''}): route n/a")
        _ROUTE_OPTION["v"] = want_route = False
        r = call(a, cmd[:-2])
    if r.returncode != 0:
        msg = r.stderr.strip()
        hint = ""
        if any(k in msg for k in ("--charges", "--zones", "--tariffs", "--obs", "xtraction", "not exist",
                                  "directory")):
            hint = ("\nthis `urbantoll solve` has no charging yet (issue 12: --obs DIR, --zones, "
                    "--tariffs, --charges); use a build with them, or --charges FILE to compare an "
                    "existing charges.csv")
        sys.exit(f"urbantoll solve failed (exit {r.returncode}): {' '.join(cmd)}\n{msg}{hint}")
    if want_route and os.path.exists(route + ".part"):
        os.replace(route + ".part", route)
    os.replace(charges + ".part", charges)
    log(f"solved {config}/{spec['name']} in {time.monotonic() - t0:.1f} s")
    return charges, (route if os.path.exists(route) else None)


def derived_sections(a, city):
    """Urban Trench sections derived from an OSM city's buildings (cached in OUT_DIR)."""
    name = "derived-sections.geojson" if city["name"] == "london" else f"{city['name']}-derived-sections.geojson"
    path = os.path.join(a.out, name)
    if not os.path.exists(path):
        run([urbantoll(a), "trench", "derive", "--city", city["map"], "--out", path + ".part.geojson"],
            "urbantoll trench derive", a)
        os.replace(path + ".part.geojson", path)
    return path


def read_route(path):
    """solve --route CSV -> {vehicle: [(segment, from_along_m, to_along_m, start_ns, end_ns,
    evidence), ...]} in file (driving) order."""
    rows = read_csv(path)
    need = {"vehicle", "segment", "from_along_m", "to_along_m"}
    if rows and not need <= set(rows[0]):
        sys.exit(f"{path}: columns {sorted(need - set(rows[0]))} missing")
    out = {}
    for i, r in enumerate(rows, start=2):
        try:
            out.setdefault(r["vehicle"], []).append(
                (r["segment"], float(r["from_along_m"]), float(r["to_along_m"]),
                 int(r["start_ns"]) if r.get("start_ns") else None,
                 int(r["end_ns"]) if r.get("end_ns") else None, r.get("evidence", "")))
        except ValueError as e:
            sys.exit(f"{path}:{i}: {e}")
    return out


# --- baselines: plain fixes matched by `urbantoll roads match` ---------------------------------

def plain_fixes(a, spec, run_dir):
    """`solve --mode track` without the map on a run: {vehicle: per-vehicle fixes CSV} (cached)."""
    out = os.path.join(solve_dir(a), "plain-track", spec["name"])
    index = os.path.join(out, "vehicles.json")
    if os.path.exists(index):
        return {v: os.path.join(out, f) for v, f in json.load(open(index)).items()}
    os.makedirs(out, exist_ok=True)
    tmp = os.path.join(out, "fixes.tmp.csv")
    run([urbantoll(a), "solve", "--obs", run_dir, "--nav", os.path.join(a.data, NAV), "--systems", "G",
         "--mode", "track", "--out", tmp, "--quiet"], "urbantoll solve (plain track)", a)
    with open(tmp, newline="") as f:
        rd = csv.reader(f)
        header = next(rd)
        if "vehicle" not in header:
            sys.exit(f"{tmp}: no vehicle column (solve --obs DIR)")
        k = header.index("vehicle")
        by_v = {}
        for row in rd:
            by_v.setdefault(row[k], []).append(row)
    files = {}
    for v, rows in by_v.items():
        files[v] = f"{v}.fixes.csv"
        with open(os.path.join(out, files[v]), "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
    os.replace(tmp, os.path.join(out, "fixes.csv"))
    json.dump(files, open(index, "w"), indent=1)
    return {v: os.path.join(out, f) for v, f in files.items()}


def baseline_match(a, city, spec, run_dir, method, fixes):
    """`roads match --method` on each vehicle's plain fixes: {vehicle: matched CSV} or None."""
    out = os.path.join(solve_dir(a), method, spec["name"])
    os.makedirs(out, exist_ok=True)
    roads = city["map"] or os.path.join(run_dir, "roads.geojson")
    result, failed = {}, []

    def one(v):
        path = os.path.join(out, f"{v}.csv")
        if not os.path.exists(path):
            r = call(a, [urbantoll(a), "roads", "match", "--roads", roads, "--fixes", fixes[v],
                         "--method", method, "--out", path + ".part.csv", "--quiet"])
            if r.returncode != 0:
                failed.append(f"{v}: {r.stderr.strip()[-300:]}")
                return
            os.replace(path + ".part.csv", path)
        result[v] = path

    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        list(ex.map(one, sorted(fixes)))
    if failed:
        log(f"{method}/{spec['name']}: roads match failed for {len(failed)} vehicles: {failed[0]}")
        if not result:
            return None
    return result


def matched_route(roads, rows, max_gap_s=BASELINE_MAX_GAP_S, break_unmatched=False):
    """A baseline's route from its per-fix matches (week, tow, segment, along_m), joined as the
    truth oracle joins truth positions (Roads.step_pieces: same segment along it, a shared node
    through it, else the shortest legal path). The chain breaks after more than max_gap_s between
    two matched fixes (unmatched fixes in between are skipped; with break_unmatched every unmatched
    fix breaks it) and where no path is within the HMM's plausibility bound BASELINE_SPEED_MPS * dt
    + BASELINE_SLACK_M (docs/map-matching-baselines.md). Returns (timed pieces, chains = timed
    polylines [(x, y, t)], stats)."""
    pieces, chains = [], []
    st = {"fixes": 0, "matched": 0, "breaks": 0, "implausible": 0, "unknown_segments": 0}
    prev = path = None
    for r in rows:
        st["fixes"] += 1
        seg = r.get("segment") or ""
        if not seg or seg not in roads.segs:
            st["unknown_segments"] += bool(seg)
            if break_unmatched:
                prev = None
            continue
        st["matched"] += 1
        t = utc_seconds(gps_to_utc(int(r["week"]), float(r["tow"])))
        s = min(max(float(r["along_m"]), 0.0), roads.length(seg))
        step = None
        if prev is not None and 0 < t - prev[2] <= max_gap_s:
            step, _kind = roads.step_pieces(prev[0], prev[1], seg, s,
                                            BASELINE_SPEED_MPS * (t - prev[2]) + BASELINE_SLACK_M)
            st["implausible"] += step is None
        if step is None:
            st["breaks"] += prev is not None
            q = roads.point_at(seg, s)
            path = [(q[0], q[1], t)]
            chains.append(path)
        else:
            pts = roads.pieces_points(step)
            seg_lengths = [math.dist(pts[i], pts[i + 1]) for i in range(len(pts) - 1)]
            total, acc = sum(seg_lengths), 0.0
            for i in range(1, len(pts)):
                acc += seg_lengths[i - 1]
                path.append((pts[i][0], pts[i][1], prev[2] + (acc / total if total > 0 else 1.0) * (t - prev[2])))
            pieces.extend(timed_pieces(step, prev[2], t))
        prev = (seg, s, t)
    return pieces, chains, st


def baseline_charges(run_name, vehicle, chains, planar):
    """Charge-like rows of a baseline: its route clipped to each zone by the oracle's clip."""
    rows = []
    for z in planar:
        for path in chains:
            if len(path) < 2:
                continue
            _m, iv = clip_truth(z, path)
            rows += [{"vehicle": vehicle, "zone": z.id, "trip": "baseline", "_m": m, "_t0": t0,
                      "_t1": t1, "evidence": "good"} for t0, t1, m in iv]
    return rows


# --- route recall, precision, junction decisions ----------------------------------------------

def iv_union(intervals):
    """Union of intervals [a, b] (either order) as sorted disjoint [lo, hi] lists; empty ones dropped."""
    out = []
    for lo, hi in sorted((min(x, y), max(x, y)) for x, y in intervals):
        if hi - lo <= 0:
            continue
        if out and lo <= out[-1][1]:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return out


def iv_length(u):
    return sum(hi - lo for lo, hi in u)


def iv_overlap(u, v):
    """Length of the intersection of two unions (sorted, disjoint)."""
    i = j = 0
    total = 0.0
    while i < len(u) and j < len(v):
        lo, hi = max(u[i][0], v[j][0]), min(u[i][1], v[j][1])
        if hi > lo:
            total += hi - lo
        if u[i][1] < v[j][1]:
            i += 1
        else:
            j += 1
    return total


def route_sets(pieces, directed=True):
    """{key: union of along intervals}; key (segment, +1 with / -1 against its direction), or the
    segment alone when not directed. Pieces shorter than MIN_PIECE_M are ignored."""
    raw = {}
    for p in pieces:
        sid, a, b = p[0], p[1], p[2]
        if abs(b - a) < MIN_PIECE_M:
            continue
        raw.setdefault((sid, 1 if b > a else -1) if directed else sid, []).append((a, b))
    return {k: iv_union(v) for k, v in raw.items()}


def route_cover(truth_pieces, dec_pieces, directed=True):
    """(truth m, decoded m, common m): lengths of the two routes' unions and of their overlap."""
    t, d = route_sets(truth_pieces, directed), route_sets(dec_pieces, directed)
    common = sum(iv_overlap(u, d[k]) for k, u in t.items() if k in d)
    return (sum(iv_length(u) for u in t.values()), sum(iv_length(u) for u in d.values()), common)


def transitions(pieces, roads, tol_m=JOIN_TOL_M):
    """(from segment, to segment) of consecutive pieces on different segments that join (the
    first's end point within tol_m of the second's start point); pieces shorter than MIN_PIECE_M
    and on segments the network lacks are skipped (a join across them still counts)."""
    out, prev = [], None
    for p in pieces:
        sid, a, b = p[0], p[1], p[2]
        if abs(b - a) < MIN_PIECE_M or sid not in roads.segs:
            continue
        if prev is not None and prev[0] != sid:
            if math.dist(roads.point_at(prev[0], prev[2]), roads.point_at(sid, a)) <= tol_m:
                out.append((prev[0], sid))
        prev = (sid, a, b)
    return out


def route_record(truth_pieces, dec_pieces, roads):
    """Route metrics of one vehicle (docstring of the module: recall, precision, junctions)."""
    rec = {"truth_driven_m": sum(abs(p[2] - p[1]) for p in truth_pieces)}
    if dec_pieces is None:
        return rec
    rec["decoded_driven_m"] = sum(abs(p[2] - p[1]) for p in dec_pieces)
    rec["truth_m"], rec["decoded_m"], rec["common_m"] = route_cover(truth_pieces, dec_pieces, True)
    rec["truth_any_m"], rec["decoded_any_m"], rec["common_any_m"] = route_cover(truth_pieces, dec_pieces, False)
    tt = set(transitions(truth_pieces, roads))
    left = {x for x, _ in tt}
    dec = transitions(dec_pieces, roads)
    rec["transitions"] = len(dec)
    wrong = [(x, y) for x, y in dec if x in left and (x, y) not in tt]
    rec["wrong_junctions"] = len(wrong)
    # of which reversals: back through the node the truth came through (y -> x is a truth
    # transition): along-track noise across a node more than a wrong turn
    rec["wrong_reversals"] = sum(1 for x, y in wrong if (y, x) in tt)
    rec["off_route_transitions"] = sum(1 for x, _ in dec if x not in left)
    rec["unknown_segments"] = sum(1 for p in dec_pieces if p[0] not in roads.segs)
    return rec


def route_summary(rrecs):
    """Length-weighted route figures over vehicles; None values when no decoded route."""
    have = [r for r in rrecs if "truth_m" in r]
    if not have:
        return {"route_recall": None, "route_precision": None, "wrong_junctions_per_km": None}
    s = lambda k: sum(r[k] for r in have)
    div = lambda x, y: x / y if y > 0 else float("nan")
    return {
        "route_recall": div(s("common_m"), s("truth_m")),
        "route_precision": div(s("common_m"), s("decoded_m")),
        "route_recall_any_direction": div(s("common_any_m"), s("truth_any_m")),
        "route_precision_any_direction": div(s("common_any_m"), s("decoded_any_m")),
        "wrong_junctions": s("wrong_junctions"), "wrong_reversals": s("wrong_reversals"),
        "transitions": s("transitions"),
        "off_route_transitions": s("off_route_transitions"),
        "wrong_junctions_per_km": div(s("wrong_junctions"), s("truth_driven_m") / 1000.0),
        # every metre as often as driven: the unions above do not see a stretch decoded twice
        "decoded_driven_over_truth_driven": div(s("decoded_driven_m"), s("truth_driven_m")),
        "truth_route_m": s("truth_m"), "decoded_route_m": s("decoded_m"),
        "truth_driven_m": s("truth_driven_m"), "route_vehicles": len(have),
    }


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


# --- the table: city x seed x config ----------------------------------------------------------

def table_row(city, seed, config, recs, rrecs, source):
    s = summary(recs)
    ent = [r for r in recs if r["entered"]]
    signed = [(r["charged_m"] - r["truth_m"]) / r["truth_m"] for r in ent]
    truth_in = sum(r["truth_m"] for r in ent)
    row = {
        "city": city, "seed": seed, "config": config, "source": source,
        "vehicles": len({(r["run"], r["vehicle"]) for r in recs}), "vehicle_zones": len(recs),
        "entered": s["entered"], "rel_err_p50": s["rel_err_p50"], "rel_err_p95": s["rel_err_p95"],
        "rel_err_max": s["rel_err_max"], "within_1pct": s["within_1pct"],
        "false_charges": s["false_charges"], "false_charged_m": s["false_charged_m"],
        "missed": s["missed"], "missed_truth_m": s["missed_truth_m"],
        "mean_signed_err": statistics.fmean(signed) if signed else float("nan"),
        "total_bias": (sum(r["charged_m"] for r in ent) - truth_in) / truth_in if truth_in > 0 else float("nan"),
        "truth_inside_m": truth_in,
    }
    row.update(route_summary(rrecs) if rrecs is not None else route_summary([]))
    return row


def fmt(x, d=2, scale=1.0, unit=""):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{scale * x:.{d}f}{unit}"


def table_markdown(rows):
    lines = ["| city | seed | config | vehicles entered | \\|rel err\\| p50 | p95 | max | within 1 % | "
             "false charges | missed | mean signed err | route recall | precision | wrong junctions/km |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['city']} | {r['seed']} | {r['config']} | {r['entered']}/{r['vehicle_zones']} | "
            f"{fmt(r['rel_err_p50'], 2, 100, ' %')} | {fmt(r['rel_err_p95'], 2, 100, ' %')} | "
            f"{fmt(r['rel_err_max'], 2, 100, ' %')} | {r['within_1pct']}/{r['entered']} | "
            f"{r['false_charges']} ({fmt(r['false_charged_m'], 1)} m) | {r['missed']} | "
            f"{fmt(r['mean_signed_err'], 2, 100, ' %')} | {fmt(r['route_recall'], 2, 100, ' %')} | "
            f"{fmt(r['route_precision'], 2, 100, ' %')} | {fmt(r['wrong_junctions_per_km'], 2)} |")
    return "\n".join(lines)


def evaluate_city(a, name, configs, seconds_log):
    """Simulate, judge and tabulate one city: dict with rows, per-config summaries, records."""
    city = city_setup(a, name)
    if city is None:
        return None
    specs = fleets(a, name)
    with ThreadPoolExecutor(max_workers=a.jobs) as ex:
        sims = list(ex.map(lambda sp: (sp, simulate(a, city, sp)), specs))
    for sp, (_, secs) in sims:
        if secs is not None:
            ve = sp["vehicles"] * sp["duration"]
            log(f"simulated {sp['name']} ({sp['vehicles']} x {sp['duration']} s) in {secs:.1f} s: "
                f"{ve / secs:.0f} vehicle-epochs/s")
            seconds_log[sp["name"]] = {"seconds": secs, "vehicles": sp["vehicles"], "duration": sp["duration"]}
    zones, tariffs, zinfo = city_zone(a, city, sims[0][1][0])
    runs, info, by_fleet, step_stats = {}, {}, {}, {}
    for sp, (run_dir, _) in sims:
        extra = {}
        t0 = time.monotonic()
        truth, stats, lengths, planar = truth_of_run(run_dir, zones, a.merge_zones, extra)
        runs[sp["name"]] = (truth, stats, lengths, run_dir)
        info[sp["name"]] = dict(extra, spec=sp, dir=run_dir)
        by_fleet[sp["fleet"]] = by_fleet.get(sp["fleet"], 0) + len(truth)
        for k, v in stats.items():
            step_stats[k] = max(step_stats.get(k, 0), v) if k.startswith("max") else step_stats.get(k, 0) + v
        log(f"truth of {sp['name']}: {len(truth)} vehicles in {time.monotonic() - t0:.1f} s")
    zone_ids = [z.id for z in planar]
    srcs = [inf["truth_route"] for inf in info.values()]
    from_csv = [x for x in srcs if x["source"] == "simulator route.csv"]
    truth_route = ("simulator route.csv" if len(from_csv) == len(srcs) else
                   "reconstructed from truth.csv" if not from_csv else
                   f"simulator route.csv in {len(from_csv)} of {len(srcs)} runs, else reconstructed from truth.csv")
    if from_csv:
        truth_route += (" (length vs the reconstruction from truth.csv: max relative difference "
                        f"{max(x['max_rel_length_diff'] for x in from_csv):.3g}, max "
                        f"{max(x['max_abs_length_diff_m'] for x in from_csv):.3f} m per vehicle)")
        if any(x["reconstructed_vehicles"] for x in from_csv):
            truth_route += f"; {sum(x['reconstructed_vehicles'] for x in from_csv)} vehicles reconstructed"
    log(f"{name}: truth route: {truth_route}")
    entered = sum(1 for t, *_ in runs.values() for v in t.values() if any(v[z][0] > 0 for z in zone_ids))
    nveh = sum(len(t) for t, *_ in runs.values())
    fleet = {"city": name, "vehicles": nveh, "by_fleet": ", ".join(f"{k} {n}" for k, n in by_fleet.items()),
             "entered": entered, "not_entered": nveh - entered, "steps": step_stats,
             "seeds": a.seeds, "zones": zone_ids, "zones_file": zones, "tariffs_file": tariffs,
             "zone_info": zinfo, "truth_route": truth_route,
             "truth_route_runs": {rn: inf["truth_route"] for rn, inf in info.items()}}
    log(f"{name}: {nveh} vehicles ({fleet['by_fleet']}); entered a zone: {entered}; truth steps: {step_stats}")
    for rn, (truth, _s, lengths, _d) in runs.items():
        for v in sorted(truth):
            inside = ", ".join(f"{z} {truth[v][z][0]:.1f} m/{len(truth[v][z][1])} entries"
                               for z in zone_ids if truth[v][z][0] > 0)
            log(f"  {rn}/{v}: path {lengths[v]:.1f} m; inside: {inside or 'none'}")
    source = f"`urbantoll solve` ({a.bin}); baselines: `roads match` on `solve --mode track` fixes made without the map"
    out = {"fleet": fleet, "runs": runs, "results": {}, "records": {}, "route_records": {}, "rows": [],
           "source": source, "seed_of": {rn: inf["spec"]["seed"] for rn, inf in info.items()}}
    if a.write_truth_charges or a.charges:
        return out
    sections = {}
    for c in configs:
        if c in BASELINES:
            continue
        if "@sections" in CONFIGS[c] and not sections:
            for rn, inf in info.items():
                sections[rn] = (os.path.join(inf["dir"], "sections.geojson") if city["kind"] == "scene"
                                else derived_sections(a, city))
    for c in configs:
        charges, routes, notes = {}, {}, []
        if c in BASELINES:
            def one_run(rn):
                inf = info[rn]
                fixes = plain_fixes(a, inf["spec"], inf["dir"])
                matched = baseline_match(a, city, inf["spec"], inf["dir"], c, fixes)
                if matched is None:
                    return rn, None, None, {}
                rows, rts, st_all = {}, {}, {}
                for v, path in matched.items():
                    pieces, chains, st = matched_route(inf["roads"], read_csv(path), a.baseline_max_gap,
                                                       a.baseline_break_unmatched)
                    rows[(rn, v)] = baseline_charges(rn, v, chains, inf["planar"])
                    rts[v] = pieces
                    for k, x in st.items():
                        st_all[k] = st_all.get(k, 0) + x
                return rn, rows, rts, st_all
            done = [one_run(rn) for rn in runs]
            if any(r[1] is None for r in done):
                log(f"{name}: baseline {c} unavailable (roads match failed): skipped")
                continue
            st_tot = {}
            for rn, rows, rts, st in done:
                charges[rn], routes[rn] = rows, rts
                for k, x in st.items():
                    st_tot[k] = st_tot.get(k, 0) + x
            notes.append(f"matches: {st_tot}")
        else:
            if "@sections" in CONFIGS[c] and any(not os.path.exists(p) for p in sections.values()):
                log(f"{name}: {c} needs sections: none for this city; skipped")
                continue
            with ThreadPoolExecutor(max_workers=a.jobs) as ex:
                paths = dict(zip(runs, ex.map(lambda rn: solve_run(a, city, info[rn]["spec"], info[rn]["dir"], c,
                                                                   sections.get(rn), zones, tariffs), runs)))
            for rn, (ch, rt) in paths.items():
                charges[rn] = read_charges(ch, rn)
                routes[rn] = None if rt is None else {v: p for v, p in read_route(rt).items()}
        recs, unknown = compare(runs, lambda rn: charges[rn], zone_ids, a.merge_zones)
        if unknown:
            log(f"{name}/{c}: charges not in the fleet: {unknown}")
        rrecs = []
        for rn, (truth, *_r) in runs.items():
            for v in sorted(truth):
                dec = None if routes[rn] is None else routes[rn].get(v, [])
                rr = route_record(info[rn]["pieces"][v], dec, info[rn]["roads"])
                rr.update(run=rn, vehicle=v, seed=info[rn]["spec"]["seed"])
                rrecs.append(rr)
        have_route = all(routes[rn] is not None for rn in runs)
        out["results"][c], out["records"][c], out["route_records"][c] = summary(recs), recs, rrecs
        out.setdefault("notes", {})[c] = notes
    add_rows(a, out)
    return out


def add_rows(a, out):
    """The table's rows of a city: per seed and over all seeds, per configuration."""
    name = out["fleet"]["city"]
    for c in out["records"]:
        for rec in out["records"][c]:
            rec["seed"] = out["seed_of"][rec["run"]]
    out["rows"] = []
    for seed in a.seeds + ["all"]:
        for c in out["results"]:
            recs = [r for r in out["records"][c] if seed == "all" or r["seed"] == seed]
            rrecs = [r for r in out["route_records"].get(c, []) if seed == "all" or r["seed"] == seed]
            have = any("truth_m" in r for r in rrecs)
            out["rows"].append(table_row(name, seed, c, recs, rrecs if have else None,
                                         "baseline" if c in BASELINES else "system"))


def write_reports(a, done, seconds_log, final):
    rows = [r for c in done.values() for r in c["rows"]]
    parts = []
    if rows:
        parts += [table_markdown(rows), ""]
    for name, c in done.items():
        f = c["fleet"]
        zi = f["zone_info"]
        zline = (f"zone {', '.join(f['zones'])} ({zi.get('zone')})" if "zone" in zi else
                 f"drawn zone {', '.join(f['zones'])}: {fmt(zi.get('area_m2', float('nan')) / 1e6, 3)} km², "
                 f"{fmt(zi.get('road_fraction'), 1, 100)} % of {fmt(zi.get('road_m', float('nan')) / 1000, 2)} km of road inside")
        simline = "; ".join(f"{k} {v['vehicles']} x {v['duration']} s in {v['seconds']:.0f} s"
                            for k, v in seconds_log.items() if k in c["runs"]) or "cached"
        parts += [f"### {name}", "", f"{zline}; sims: {simline}; truth route: "
                  f"{f.get('truth_route', 'reconstructed from truth.csv')}.", ""]
        if c["results"]:
            parts += [markdown(c["results"], f, c["source"]), ""]
            for cfg in c["results"]:
                n = list(c.get("notes", {}).get(cfg, []))
                rs = route_summary(c["route_records"].get(cfg, []))
                if rs["route_recall"] is not None:
                    n.insert(0, f"route (all seeds): recall {fmt(rs['route_recall'], 2, 100, ' %')} "
                             f"(any direction {fmt(rs['route_recall_any_direction'], 2, 100, ' %')}), precision "
                             f"{fmt(rs['route_precision'], 2, 100, ' %')} (any direction "
                             f"{fmt(rs['route_precision_any_direction'], 2, 100, ' %')}), decoded / truth metres "
                             f"driven {fmt(rs['decoded_driven_over_truth_driven'], 4)}; wrong junctions "
                             f"{rs['wrong_junctions']} (of which reversals {rs['wrong_reversals']}) of "
                             f"{rs['transitions']} transitions over {fmt(rs['truth_driven_m'] / 1000, 1)} km, "
                             f"{rs['off_route_transitions']} more out of segments the truth never left")
                if n:
                    parts.append(f"- {cfg}: {'; '.join(n)}")
            parts.append("")
    md = "\n".join(parts)
    if a.md:
        open(a.md + ".part", "w").write(md + "\n")
        os.replace(a.md + ".part", a.md)
    if a.json:
        first = next(iter(done.values()), None)
        doc = {"table": rows, "sim_seconds": seconds_log, "complete": final,
               "cities": {n: {"fleet": c["fleet"], "results": c["results"], "records": c["records"],
                              "route_records": c["route_records"]} for n, c in done.items()}}
        if first is not None:  # the single-city layout of before (tests/cli/e2e_charges.sh reads it)
            doc.update(fleet=first["fleet"], source=first["source"], results=first["results"],
                       records=first["records"])
        with open(a.json + ".part", "w") as fh:
            json.dump(doc, fh, indent=1, default=str)
        os.replace(a.json + ".part", a.json)
    return md


# --- self-test ------------------------------------------------------------------------------

def self_test(zones_path, tariffs_path=None):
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
    # route metrics: interval unions per (segment, direction) on the along axis
    u = iv_union([(0, 10), (15, 5), (20, 25), (30, 30)])
    check("interval union: pieces merged, reversed read as [lo, hi], empty dropped", len(u), 2, 0)
    check("  union length", iv_length(u), 20.0, 1e-12)
    check("  overlap with [10, 22]", iv_overlap(u, iv_union([(10, 22)])), 7.0, 1e-12)
    check("  overlap with disjoint", iv_overlap(u, [[15, 20], [26, 29]]), 0.0, 0)
    loop_twice = [("w:0", 0.0, 100.0), ("w:1", 0.0, 100.0), ("w:2", 0.0, 100.0), ("w:3", 0.0, 100.0),
                  ("w:0", 0.0, 100.0), ("w:1", 0.0, 100.0)]
    dec = [("w:0", 0.0, 100.0), ("w:1", 0.0, 50.0)]
    t_m, d_m, c_m = route_cover(loop_twice, dec)
    check("loop driven twice: truth route counts each metre once", t_m, 400.0, 1e-9)
    check("  recall", c_m / t_m, 150.0 / 400.0, 1e-12)
    check("  precision", c_m / d_m, 1.0, 1e-12)
    t_m, d_m, c_m = route_cover([("x:0", 0.0, 60.0)], [("x:0", 60.0, 10.0), ("x:0", 20.0, 30.0)])
    check("driven the wrong way: directed overlap", c_m, 10.0, 1e-12)
    t_m, d_m, c_m = route_cover([("x:0", 0.0, 60.0)], [("x:0", 60.0, 10.0), ("x:0", 20.0, 30.0)], False)
    check("  any direction: overlap", c_m, 50.0, 1e-12)
    check("  any direction: decoded metres (union)", d_m, 50.0, 1e-12)
    truth = [("w:0", 0.0, 100.0), ("w:1", 0.0, 100.0), ("w:2", 0.0, 100.0)]
    dec = [("w:0", 0.0, 100.0), ("w:1", 0.0, 100.0), ("w:1", 100.0, 100.0), ("x:0", 0.0, 50.0),
           ("w:2", 50.0, 100.0)]  # into x:0 where the truth took w:2, then a gap back onto w:2
    check("decoded transitions (a jump is none; a zero-length piece is skipped)",
          len(transitions(dec, roads)), 2, 0)
    rr = route_record(truth, dec, roads)
    check("  wrong junction decisions", rr["wrong_junctions"], 1, 0)
    check("  off-route transitions", rr["off_route_transitions"], 0, 0)
    check("  truth driven m", rr["truth_driven_m"], 300.0, 1e-9)
    jitter = [("w:0", 0.0, 100.0), ("w:1", 0.0, 10.0), ("w:1", 10.0, 0.0), ("w:0", 100.0, 95.0),
              ("w:0", 95.0, 100.0), ("w:1", 0.0, 100.0)]  # back across the node w:0/w:1 and on
    rr = route_record(truth, jitter, roads)
    check("noise back across a node: one wrong junction", rr["wrong_junctions"], 1, 0)
    check("  ... a reversal", rr["wrong_reversals"], 1, 0)
    check("  ... decoded / truth driven", rr["decoded_driven_m"] / rr["truth_driven_m"], 230.0 / 300.0, 1e-12)
    # a baseline's route from per-fix matches: joined like the truth, broken by a long gap
    rows = [{"week": "1590", "tow": str(t), "segment": sg, "along_m": str(al)} for t, sg, al in
            [(100, "w:0", 10), (101, "w:0", 30), (102, "", ""), (103, "w:0", 60), (104, "w:1", 20),
             (119, "x:0", 5), (120, "x:0", 25)]]
    pieces, chains, st = matched_route(roads, rows)
    check("matched route: metres along the network", sum(abs(b - a) for _, a, b, *_t in pieces),
          20 + 30 + 40 + 20 + 20, 1e-9)
    check("  chains (a 15 s gap breaks)", len(chains), 2, 0)
    check("  time at the node w:0 -> w:1", [p for p in pieces if p[0] == "w:1"][0][3], utc_seconds(
        gps_to_utc(1590, 103)) + 40.0 / 60.0, 1e-9)
    _p, chains2, st2 = matched_route(roads, rows, break_unmatched=True)
    check("  --baseline-break-unmatched: the unmatched fix breaks too", len(chains2), 3, 0)
    # the simulator's route.csv as the truth route, against the reconstruction from truth.csv:
    # round the one-way loop's corner w:0 -> w:1, then along x:0 and a U-turn at its dead end
    # between two epochs (the reconstruction, epoch to epoch, misses the 2 x 5 m to the turning point)
    trows = []
    for i, (sg, al, lat) in enumerate([("w:0", 10, 0), ("w:0", 50, 0), ("w:0", 90, 0), ("w:1", 30, 0),
                                       ("x:0", 20, -2), ("x:0", 60, -2), ("x:0", 95, -2), ("x:0", 85, 2)]):
        x, y = roads.point_at(sg, al)
        if sg == "x:0":  # east along y = 100: right of travel = south; the U-turn's lane is north
            y -= lat
        lon, lat_deg = f0.lonlat(x, y)
        trows.append({"vehicle": "v1", "segment": sg, "lon": str(lon), "lat": str(lat_deg),
                      "lateral": str(-lat if sg == "x:0" else 0), "week": "1590", "tow": str(100 + i)})
    rec = []
    truth_path(roads, trows[:4], {}, rec)
    rec2 = []
    truth_path(roads, trows[4:], {}, rec2)
    check("reconstruction: corner w:0 -> w:1 via the node", pieces_length(rec), 90 + 30, 1e-6)
    check("reconstruction: U-turn between epochs cut short", pieces_length(rec2), 40 + 35 + 10, 1e-6)
    with tempfile.TemporaryDirectory() as td:
        rp_ = os.path.join(td, "route.csv")
        with open(rp_, "w") as f:
            f.write(",".join(SIM_ROUTE_COLUMNS) + "\n")
            for v, sg, a_, b_, t0, t1 in [("v1", "w:0", 10, 100, 100, 102.2), ("v1", "w:1", 0, 30, 102.2, 103),
                                          ("v2", "x:0", 20, 100, 100, 102.4), ("v2", "x:0", 100, 85, 102.4, 103)]:
                f.write(f"{v},{sg},{a_ * 1.0001:.3f},{b_ * 1.0001:.3f},1590,{t0},1590,{t1}\n")
        saved = dict(roads.map_len)
        roads.map_len.update({k: roads.length(k) * 1.0001 for k in roads.segs})  # the writer's metres
        sim = read_sim_route(rp_, roads)
        roads.map_len = saved
        check("route.csv read: vehicles", len(sim), 2, 0)
        check("  along rescaled to the network (and clamped)", sim["v1"][0][2], 100.0, 1e-9)
        check("  v1 length", pieces_length(sim["v1"]), 120.0, 2e-3)
        check("  v2 length: the U-turn's turning point", pieces_length(sim["v2"]), 95.0, 2e-3)
        check("  start time", sim["v1"][1][3], utc_seconds(gps_to_utc(1590, 102.2)), 1e-9)
        worst, wv, wabs, n = compare_route_lengths(sim, {"v1": rec, "v2": rec2})
        check("  length vs reconstruction: max relative difference", worst, 10.0 / 85.0, 3e-5)
        check("  ... of the U-turn vehicle, metres", wabs, 10.0, 2e-3)
        print(f"       (worst vehicle {wv}, {n} compared)")
        with open(rp_, "w") as f:
            f.write("vehicle,trip,segment,from_along_m,to_along_m,start_ns,end_ns,evidence\n")
        check("  solve's route.csv is not the simulator's", read_sim_route(rp_, roads) is None, True, 0)
    # the drawn zone: a rotated, elongated grid (12 x 5 streets, 80 m blocks)
    rot = math.radians(29.0)
    rp = lambda x, y: (x * math.cos(rot) - y * math.sin(rot), x * math.sin(rot) + y * math.cos(rot))
    gfeats = []
    for i in range(12):
        for j in range(5):
            for k, (dx, dy) in enumerate(((80, 0), (0, 80))):
                if (i == 11 and dx) or (j == 4 and dy):
                    continue
                a_, b_ = rp(80 * i, 80 * j), rp(80 * i + dx, 80 * j + dy)
                gfeats.append({"geometry": {"coordinates": [deg(*a_), deg(*b_)]},
                               "properties": {"id": f"g{i}_{j}:{k}", "oneway": False}})
    grid = Roads(frame=f0, features=gfeats)
    ring, zinfo = draw_zone(grid)
    check("drawn zone: 6 vertices", len(ring) - 1, 6, 0)
    check("  strictly convex, counter-clockwise", convex_ccw(ring), True, 0)
    check("  deterministic", draw_zone(grid)[0] == ring, True, 0)
    gz = PlanarZone("g", "", [[ring]])
    check("  road length inside (exact clip)", road_fraction_inside(grid, gz), ZONE_ROAD_FRACTION, 0.02)
    check("  major axis along the grid's long side [deg]", (zinfo["axes_deg"] - 29.0 + 90) % 180 - 90, 0.0, 2.0)
    street = [rp(80 * i, 160) for i in range(12)]  # the central long street, one polyline
    check("  the central long street: inside once, in its middle", len(gz.clip(street)), 1, 0)
    check("  ... both ends outside", not gz.contains(street[0]) and not gz.contains(street[-1]), True, 0)
    with tempfile.TemporaryDirectory() as tmpd:
        zp = os.path.join(tmpd, "grid-zone.geojson")
        info = write_drawn_zone(grid, "grid-zone", zp)
        back = load_zones(zp, f0)
        check("  GeoJSON round trip: one zone with its id", len(back) == 1 and back[0].id == "grid-zone", True, 0)
        check("  GeoJSON round trip: area", back[0].area_m2(), info["area_m2"], 1e-6 * info["area_m2"])
        if tariffs_path and os.path.exists(tariffs_path):
            tp = os.path.join(tmpd, "t.json")
            write_city_tariff(tariffs_path, "grid-zone", tp)
            t_new, t_old = json.load(open(tp)), json.load(open(tariffs_path))
            first = next(iter(t_old["zones"]))
            check("  tariff copy: the zone renamed", list(t_new["zones"]) == ["grid-zone"], True, 0)
            check("  tariff copy: same rules", t_new["zones"]["grid-zone"]["classes"] ==
                  t_old["zones"][first]["classes"], True, 0)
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
    p.add_argument("--cities", default="london", help=f"comma-separated: {', '.join(CITIES)}")
    p.add_argument("--shared", help="shared data folder (default: ../shared/data beside the repository)")
    p.add_argument("--seeds", default=SEEDS)
    p.add_argument("--vehicles", type=int, default=20, help="random-route vehicles per seed")
    p.add_argument("--duration", type=int, default=600, help="random fleet duration [s]")
    p.add_argument("--city-vehicles", metavar="CITY=N,...", help="per-city --vehicles")
    p.add_argument("--city-duration", metavar="CITY=S,...", help="per-city --duration")
    p.add_argument("--outside-vehicles", type=int, default=3, help="London, per seed, on OUTSIDE_ROUTE")
    p.add_argument("--boundary-vehicles", type=int, default=2, help="London, per seed, on BOUNDARY_ROUTE")
    p.add_argument("--crossing-vehicles", type=int, default=3, help="London, per seed, on CROSSING_ROUTE")
    p.add_argument("--zones", help=f"London's zones GeoJSON (default DATA_DIR/{ZONES})")
    p.add_argument("--tariffs", help=f"tariff JSON (default REPO/{TARIFFS}; other cities: a copy, zone renamed)")
    p.add_argument("--configs", default=",".join(DEFAULT_CONFIGS),
                   help=f"system: {', '.join(CONFIGS)}; baselines: {', '.join(BASELINES)}")
    p.add_argument("--jobs", type=int, default=1, help="simulations / solves in parallel")
    p.add_argument("--solve-tag", help="the system's and baselines' outputs in OUT_DIR/solve-TAG "
                   "(default OUT_DIR/solve): a new build judged on the same cached simulations")
    p.add_argument("--baseline-max-gap", type=float, default=BASELINE_MAX_GAP_S,
                   help="a baseline's route breaks after this long without a matched fix [s]")
    p.add_argument("--baseline-break-unmatched", action="store_true",
                   help="a baseline's route also breaks at every unmatched fix")
    p.add_argument("--merge-zones", action="store_true", help="one zone: the union of all features")
    p.add_argument("--charges", help="compare this charges.csv (a `run` column selects the run) "
                   "instead of running solve (one city)")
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
        sys.exit(0 if self_test(zones, os.path.join(repo, TARIFFS)) else 1)
    if not (a.bin and a.data and a.out):
        p.error("BIN_DIR DATA_DIR OUT_DIR are required")
    a.seeds = [int(s) for s in a.seeds.split(",")]
    a.zones = a.zones or os.path.join(a.data, ZONES)
    a.tariffs = a.tariffs or os.path.join(repo, TARIFFS)
    a.shared = a.shared or os.path.join(os.path.dirname(repo), "shared", "data")
    cities = [c for c in a.cities.split(",") if c]
    if "london" in cities and not os.path.exists(a.zones):
        sys.exit(f"zones file {a.zones} not found (--zones PATH)")
    configs = a.configs.split(",")
    for c in configs:
        if c not in CONFIGS and c not in BASELINES:
            sys.exit(f"unknown config {c}: one of {', '.join(list(CONFIGS) + list(BASELINES))}")
    if (a.charges or a.write_truth_charges) and len(cities) != 1:
        sys.exit("--charges / --write-truth-charges take one city (--cities)")
    os.makedirs(a.out, exist_ok=True)
    times_path = os.path.join(a.out, "sim-seconds.json")
    seconds_log = json.load(open(times_path)) if os.path.exists(times_path) else {}

    done, md = {}, ""
    for name in cities:
        t0 = time.monotonic()
        c = evaluate_city(a, name, configs, seconds_log)
        json.dump(seconds_log, open(times_path, "w"), indent=1)
        if c is None:
            continue
        if a.write_truth_charges:
            write_truth_charges(a.write_truth_charges, c["runs"])
            log(f"wrote the oracle's charges to {a.write_truth_charges} (not the system's)")
            return
        if a.charges:
            c["source"] = f"file {a.charges}"
            rows = read_charges(a.charges)
            if any(k[0] is None for k in rows) and len(c["runs"]) > 1:
                sys.exit(f"{a.charges} has no `run` column but the fleet has {len(c['runs'])} runs: "
                         "give one run (--seeds S --outside-vehicles 0 --boundary-vehicles 0 --crossing-vehicles 0) or add `run`")
            per_run = lambda rn: {(rn, k[1]): v for k, v in rows.items() if k[0] in (rn, None)}
            recs, unknown = compare(c["runs"], per_run, c["fleet"]["zones"], a.merge_zones)
            c["results"]["file"], c["records"]["file"] = summary(recs), recs
            if unknown:
                log(f"charges not in the fleet: {unknown}")
            add_rows(a, c)
        done[name] = c
        md = write_reports(a, done, seconds_log, final=False)
        log(f"== {name} done in {time.monotonic() - t0:.0f} s")
    md = write_reports(a, done, seconds_log, final=True)
    print(md)
    if len(BUILDS) > 1:
        log(f"warning: {urbantoll(a)} was rebuilt during the evaluation: {len(BUILDS)} builds used "
            "(" + ", ".join(time.strftime("%H:%M:%S", time.localtime(m)) + f": {n} calls"
                            for m, n in sorted(BUILDS.items())) + ")")


if __name__ == "__main__":
    main()
