# Shared by the audit tests (audit_report.sh, audit_http.sh): a known trip written into a SQLite
# store with the store's schema (version 4: fixes and charges, charges chained by SHA-256 as
# tolling/store/hash_chain.hpp specifies), plus the street (OSM) and zone (GeoJSON) it runs through.
#
# The street: way 100 along latitude 51.5 from lon -0.1005 to -0.0955 (3 segments), a side street
# (way 200) across it at lon -0.098. Vehicle car-1 drives east, one fix per second 1e-4 degrees
# apart from lon -0.1 (fix 0) on 2026-03-02 from 08:15:00 UTC (40 fixes). Zone "ccz" spans lon
# -0.0996 .. -0.0970: charge 1 (good) covers fixes 5..19, charge 2 (degraded, lower_bound) 20..29.
# A second vehicle with a hostile id has one charge and 3 fixes.
# Usage: make_audit_db DB OSM ZONES  (python3 standard library only)

audit_trip=2026-03-02T08:15:00Z
audit_hostile='<script>alert(1)</script>'

make_audit_db() {
  python3 - "$1" "$2" "$3" <<'PY'
import hashlib, json, math, sqlite3, sys, calendar
db_path, osm_path, zones_path = sys.argv[1:4]

# The street and the zone.
nodes = {1: (51.5, -0.1005), 2: (51.5, -0.0985), 3: (51.5, -0.0965), 4: (51.5, -0.0955),
         5: (51.499, -0.098), 6: (51.501, -0.098)}
with open(osm_path, "w") as f:
    f.write('<?xml version="1.0" encoding="UTF-8"?>\n<osm version="0.6" generator="audit test">\n')
    for i, (lat, lon) in nodes.items():
        f.write(f'  <node id="{i}" version="1" lat="{lat}" lon="{lon}"/>\n')
    for way, refs, name in ((100, (1, 2, 3, 4), "Audit Street"), (200, (5, 6), "Side Street")):
        f.write(f'  <way id="{way}" version="1">\n')
        for r in refs:
            f.write(f'    <nd ref="{r}"/>\n')
        f.write(f'    <tag k="highway" v="primary"/>\n    <tag k="name" v="{name}"/>\n  </way>\n')
    f.write("</osm>\n")
ring = [[-0.0996, 51.4995], [-0.0970, 51.4995], [-0.0970, 51.5005], [-0.0996, 51.5005], [-0.0996, 51.4995]]
json.dump({"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {"id": "ccz", "name": "Audit zone"},
           "geometry": {"type": "Polygon", "coordinates": [ring]}}]}, open(zones_path, "w"))

# GPS ns of 2026-03-02T08:15:00 UTC: GPS - UTC = 18 s since 2017.
gps_epoch = calendar.timegm((1980, 1, 6, 0, 0, 0))
t0 = (calendar.timegm((2026, 3, 2, 8, 15, 0)) - gps_epoch + 18) * 10**9
S = 10**9
m_per_deg_lon = 6378137.0 * math.pi / 180 * math.cos(math.radians(51.5))

db = sqlite3.connect(db_path)
db.executescript("""
CREATE TABLE fixes(vehicle TEXT NOT NULL, time_ns INTEGER NOT NULL, seq INTEGER NOT NULL,
  week INTEGER, tow REAL, stamp REAL, x REAL, y REAL, z REAL, lat REAL, lon REAL, h REAL,
  vel_e REAL, vel_n REAL, vel_u REAL, status TEXT, mode TEXT, hpl REAL, vpl REAL, nsat INTEGER,
  nsat_in INTEGER, excluded TEXT, road TEXT, segment TEXT, along_m REAL, lateral_m REAL,
  road_margin REAL, PRIMARY KEY(vehicle, time_ns));
CREATE TABLE charges(vehicle TEXT NOT NULL, zone TEXT NOT NULL, trip TEXT NOT NULL,
  start_ns INTEGER NOT NULL, end_ns INTEGER NOT NULL, distance_m REAL NOT NULL,
  amount_minor INTEGER NOT NULL, currency TEXT NOT NULL, evidence TEXT NOT NULL,
  status TEXT NOT NULL, band TEXT NOT NULL, vehicle_class TEXT NOT NULL, detail_json TEXT NOT NULL,
  chain_index INTEGER NOT NULL, prev_hash TEXT NOT NULL, hash TEXT NOT NULL,
  UNIQUE(vehicle, trip, zone, start_ns, band, evidence), UNIQUE(vehicle, chain_index));
CREATE INDEX charges_zone_start ON charges(zone, start_ns);
CREATE INDEX charges_start ON charges(start_ns);
PRAGMA user_version=4;
""")

def fix(vehicle, i, lon, segment):
    t = t0 + i * S
    week, tow = divmod(t / S, 604800)
    db.execute("INSERT INTO fixes VALUES(?,?,?,?,?,?,0,0,0,?,?,45,0,0,0,'ok','map_aided',?,?,9,11,'','on_road',?,0,0,5)",
               (vehicle, t, i, int(week), tow, tow, 51.5, lon, 4.0 + i % 3, 7.0, segment))

for i in range(40):
    lon = -0.1 + i * 1e-4
    fix("car-1", i, lon, "100:0" if lon < -0.0985 else "100:1")
for i in range(3):
    fix("<script>alert(1)</script>", i, -0.0990 + i * 1e-4, "100:0")

def esc(s):
    return s.replace("\\", "\\\\").replace("\n", "\\n")

chains = {}
def charge(vehicle, first, last, evidence, status, metres, minor, detail):
    index = len(chains.setdefault(vehicle, [])) + 1
    prev = chains[vehicle][-1] if chains[vehicle] else "0" * 64
    row = [vehicle, "ccz", "2026-03-02T08:15:00Z", t0 + first * S, t0 + last * S, metres, minor, "GBP",
           evidence, status, "weekday-day", "car", json.dumps(detail), index]
    text = "\n".join([esc(row[0]), esc(row[1]), esc(row[2]), str(row[3]), str(row[4]), "%.3f" % row[5], str(row[6]),
                      esc(row[7]), row[8], row[9], esc(row[10]), esc(row[11]), esc(row[12]), str(row[13])])
    h = hashlib.sha256((prev + "\n" + text).encode()).hexdigest()
    chains[vehicle].append(h)
    db.execute("INSERT INTO charges VALUES(?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", row + [prev, h])

def along(seg_start_lon, lon):
    return round((lon - seg_start_lon) * m_per_deg_lon, 3)

lon = lambda i: -0.1 + i * 1e-4
charge("car-1", 5, 19, "good", "charged", 100.0, 150,
       {"fixes": 15, "path": [{"segment": "100:0", "from_m": along(-0.1005, lon(5)), "to_m": along(-0.1005, -0.0985)},
                              {"segment": "100:1", "from_m": 0.0, "to_m": along(-0.0985, lon(19))}],
        "crossings": [{"kind": "enter", "t_ns": t0 + 5 * S, "lat": 51.5, "lon": -0.0996}], "gaps": [], "evidence": {}})
charge("car-1", 20, 29, "degraded", "lower_bound", 60.0, 50,
       {"fixes": 10, "path": [{"segment": "100:1", "from_m": along(-0.0985, lon(19)), "to_m": along(-0.0985, lon(29))}],
        "crossings": [{"kind": "exit", "t_ns": t0 + 29 * S, "lat": 51.5, "lon": -0.0970}], "gaps": [],
        "evidence": {"protection_level": 3}})
charge("<script>alert(1)</script>", 0, 2, "good", "charged", 13.9, 20,
       {"fixes": 3, "path": [{"segment": "100:0", "from_m": along(-0.1005, -0.0990), "to_m": along(-0.1005, -0.0988)}],
        "crossings": [], "gaps": [], "evidence": {}})
db.commit()
PY
}
