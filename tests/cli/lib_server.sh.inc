# Sourced by the end-to-end scripts: check reporting (ok / bad, which sets fail=1), a free loopback
# port, a bounded stop of a server process (SIGTERM, then SIGKILL), and the comparison of two fixes
# CSVs (offline solve against the fixes a replay received over DDS, road segments too).
fail=0
ok() { echo "  ok   $1"; }
bad() { echo "  FAIL $1"; fail=1; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# Stop a server process with SIGTERM and wait for it, bounded.
# stop_bounded PID [SECONDS]: returns the server's exit status, or 124 after SIGKILL when it did not
# exit within SECONDS (default 20) of SIGTERM.
# A scratch directory ($work), the server's pid ($server_pid: the caller sets it once it starts
# one) and a free metrics port ($port); on exit the server is stopped, Fast DDS's shared memory
# cleaned and $work removed.
server_test_scratch() {
  work=$(mktemp -d)
  server_pid=""
  trap server_test_cleanup EXIT
  port=$(free_port)
}
server_test_cleanup() {
  if [ -n "$server_pid" ]; then stop_bounded "$server_pid" || true; fi
  fastdds shm clean > /dev/null 2>&1 || true
  rm -rf "$work"
}
stop_bounded() {
  local pid=$1 limit=${2:-20} waited=0
  kill -TERM "$pid" 2> /dev/null || return 0
  while kill -0 "$pid" 2> /dev/null; do
    if [ "$waited" -ge $((limit * 10)) ]; then
      echo "server $pid did not exit within ${limit} s of SIGTERM: killed" >&2
      kill -KILL "$pid" 2> /dev/null || true
      wait "$pid" 2> /dev/null || true
      return 124
    fi
    sleep 0.1
    waited=$((waited + 1))
  done
  local rc=0
  wait "$pid" 2> /dev/null || rc=$?
  return "$rc"
}

# same_fixes A.csv B.csv [roads]: same rows (week, tow, status, whether positioned) and positions to
# 1 mm; with `roads` also the same road state and segment, along_m and lateral_m to 1 cm. Prints
# the first differing rows and fails otherwise.
same_fixes() {
  python3 - "$1" "$2" "${3:-}" << 'PY'
import csv, sys
a = list(csv.DictReader(open(sys.argv[1])))
b = list(csv.DictReader(open(sys.argv[2])))
roads = sys.argv[3] == "roads"
if len(a) != len(b):
    sys.exit(f"    {len(a)} solve rows, {len(b)} replay rows")
def same_road(r, s):
    if r["road"] != s["road"] or r["segment"] != s["segment"]:
        return False
    return not r["segment"] or max(abs(float(r[k]) - float(s[k])) for k in ("along_m", "lateral_m")) <= 0.011
diff = 0
for i, (r, s) in enumerate(zip(a, b)):
    same = r["week"] == s["week"] and r["tow"] == s["tow"] and r["status"] == s["status"] and bool(r["x"]) == bool(s["x"])
    if same and r["x"]:
        same = max(abs(float(r[k]) - float(s[k])) for k in "xyz") <= 1e-3
    if same and roads:
        same = same_road(r, s)
    if not same:
        if diff < 3:
            road = lambda t: f" {t['road']} {t['segment']} {t['along_m']} {t['lateral_m']}" if roads else ""
            print(f"    row {i + 2}: solve {r['tow']} {r['status']} {r['x']}{road(r)} | "
                  f"replay {s['tow']} {s['status']} {s['x']}{road(s)}")
        diff += 1
if diff:
    sys.exit(f"    {diff} of {len(a)} rows differ")
PY
}
