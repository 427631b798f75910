#!/usr/bin/env bash
# No fix lost on a crash: `urbantoll serve` is killed with SIGKILL in the middle of a replay (4
# vehicles, speed 20) and restarted on the same database; the replay keeps publishing, re-sends
# what the dead server did not answer, and ends with every epoch answered. The database then holds
# every published epoch exactly once (vehicle, sequence 1..N) and passes SQLite's integrity check.
# Usage: e2e_crash.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
hk=$data/urbannav-hk-tst-2019-drive
nav="$hk/hksc1180.19n,$hk/hksc1180.19b"
domain=49
vehicles=4
per_vehicle=300
work=$(mktemp -d)
server_pid=""
replay_pid=""
cleanup() {
  if [ -n "$replay_pid" ]; then kill "$replay_pid" 2> /dev/null || true; fi
  if [ -n "$server_pid" ]; then stop_bounded "$server_pid" || true; fi
  fastdds shm clean > /dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
rows() { sqlite3 "$work/fixes.db" "select count(*) from fixes" 2> /dev/null || echo 0; }
start_server() {  # start_server LOG
  "$bin/urbantoll" serve --domain $domain --db "$work/fixes.db" --metrics-port 0 --nav "$nav" --duration 300 \
    > "$1" 2>&1 &
  server_pid=$!
}

start_server "$work/serve1.log"
sleep 1
timeout 240 "$bin/urbantoll" replay --domain $domain --source "$hk/COM3_190428_124409.obs" --vehicles $vehicles \
  --limit $per_vehicle --speed 20 --wait-fixes 90 --retry-window 120 --match-timeout 20 \
  > "$work/replay.out" 2> "$work/replay.err" &
replay_pid=$!

# Kill the server once a third of the epochs are stored, mid-stream.
for _ in $(seq 300); do [ "$(rows)" -ge $((vehicles * per_vehicle / 3)) ] && break; sleep 0.1; done
before_kill=$(rows)
kill -KILL "$server_pid"
wait "$server_pid" 2> /dev/null || true
server_pid=""
echo "  server killed with SIGKILL after $before_kill stored fixes"
if [ "$before_kill" -gt 0 ] && [ "$before_kill" -lt $((vehicles * per_vehicle)) ]; then ok "killed mid-replay ($before_kill rows)"
else bad "server killed at $before_kill rows (not mid-replay)"; fi
sleep 2
start_server "$work/serve2.log"

replay_rc=0
wait "$replay_pid" || replay_rc=$?
replay_pid=""
json=$(tail -1 "$work/replay.out")
echo "  replay: $json"
grep "re-sent" "$work/replay.out" | sed 's/^/  /' || true
if [ "$replay_rc" -eq 0 ]; then ok "replay kept publishing through the crash (exit 0)"
else bad "replay exit $replay_rc: $(tail -3 "$work/replay.err")"; fi
published=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["published"])' "$json" 2> /dev/null || echo -1)
lost=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["lost"])' "$json" 2> /dev/null || echo -1)
if [ "$published" -eq $((vehicles * per_vehicle)) ] && [ "$lost" -eq 0 ]; then ok "every epoch answered ($published, lost 0)"
else bad "published $published, lost $lost"; fi
grep -q "stored before this start" "$work/serve2.log" && ok "restarted server: $(grep -o '[0-9]* fixes of [0-9]* vehicles stored before this start' "$work/serve2.log")"

stop_bounded "$server_pid" || bad "restarted server did not stop cleanly"
server_pid=""
total=$(rows)
distinct=$(sqlite3 "$work/fixes.db" "select count(*) from (select distinct vehicle, seq from fixes)")
complete=$(sqlite3 "$work/fixes.db" "select count(*) from (select vehicle, min(seq) a, max(seq) b, count(*) n from fixes group by vehicle) where a = 1 and b = $per_vehicle and n = $per_vehicle")
integrity=$(sqlite3 "$work/fixes.db" "pragma integrity_check")
if [ "$total" -eq $((vehicles * per_vehicle)) ]; then ok "$total rows: every published epoch stored (0 lost)"
else bad "$total rows stored, want $((vehicles * per_vehicle))"; fi
if [ "$distinct" -eq "$total" ]; then ok "0 duplicated (vehicle, seq)"; else bad "$((total - distinct)) duplicated rows"; fi
if [ "$complete" -eq $vehicles ]; then ok "each vehicle has sequences 1..$per_vehicle"
else bad "$complete of $vehicles vehicles complete"; fi
if [ "$integrity" = ok ]; then ok "integrity check ok"; else bad "integrity check: $integrity"; fi
[ "$fail" -eq 0 ] && echo "e2e_crash: nothing lost or duplicated across a SIGKILL" || exit 1
