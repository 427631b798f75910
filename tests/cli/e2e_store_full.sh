#!/usr/bin/env bash
# The store on a full disk loses nothing and says so: the database lives on a small tmpfs that is
# filled up during a replay. The server turns unhealthy (/health 503, urbantoll_store_healthy 0,
# failed commits counted and logged) and keeps the fixes queued, unpublished; once space is freed
# its commits recover and every epoch ends stored once and answered.
# Needs root for the tmpfs mount (CI runs as root); elsewhere it says it is skipped.
# Usage: e2e_store_full.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
hk=$data/urbannav-hk-tst-2019-drive
domain=51
vehicles=4
per_vehicle=300
work=$(mktemp -d)
mnt=$work/disk
mkdir -p "$mnt"
server_pid=""
replay_pid=""
mounted=0
cleanup() {
  if [ -n "$replay_pid" ]; then kill "$replay_pid" 2> /dev/null || true; fi
  if [ -n "$server_pid" ]; then stop_bounded "$server_pid" || true; fi
  if [ "$mounted" -eq 1 ]; then umount "$mnt" 2> /dev/null || true; fi
  fastdds shm clean > /dev/null 2>&1 || true
  [ -n "${KEEP:-}" ] && { cp "$work/serve.log" /tmp/store_full_serve.$$.log; cp "$work/replay.err" /tmp/store_full_replay.$$.err; cp "$work/replay.out" /tmp/store_full_replay.$$.out; } || true
  rm -rf "$work"
}
trap cleanup EXIT
if ! mount -t tmpfs -o size=16m tmpfs "$mnt" 2> /dev/null; then
  echo "e2e_store_full: skipped (cannot mount a tmpfs here: needs root)"
  exit 0
fi
mounted=1
port=$(free_port)
metric() { curl -sf "http://127.0.0.1:$port/metrics" | awk -v n="$1" '$1 == n {print $2}'; }
health() { curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$port/health"; }

"$bin/urbantoll" serve --domain $domain --db "$mnt/fixes.db" --metrics-port "$port" \
  --nav "$hk/hksc1180.19n,$hk/hksc1180.19b" --duration 300 > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 50); do [ "$(health)" = 200 ] && break; sleep 0.1; done
[ "$(health)" = 200 ] && ok "healthy at start (/health 200)" || bad "/health at start: $(health)"
# Fill the disk, leaving a few pages: the first commits succeed, then the WAL can grow no more.
dd if=/dev/zero of="$mnt/filler" bs=4k > /dev/null 2>&1 || true
rm -f "$mnt/filler.keep"
truncate -s -48k "$mnt/filler"
echo "  disk: $(df -k "$mnt" | awk 'NR==2 {print $4}') KiB free"

timeout 240 "$bin/urbantoll" replay --domain $domain --source "$hk/COM3_190428_124409.obs" --vehicles $vehicles \
  --limit $per_vehicle --speed 40 --wait-fixes 120 --match-timeout 20 > "$work/replay.out" 2> "$work/replay.err" &
replay_pid=$!
for _ in $(seq 300); do [ "$(health)" = 503 ] && break; sleep 0.1; done
code=$(health)
if [ "$code" = 503 ]; then ok "disk full: /health 503 ($(curl -s "http://127.0.0.1:$port/health" | head -c 160))"
else bad "disk full: /health $code"; fi
[ "$(metric urbantoll_store_healthy)" = 0 ] && ok "urbantoll_store_healthy 0" || bad "urbantoll_store_healthy $(metric urbantoll_store_healthy)"
failures=$(metric urbantoll_store_commit_failures_total)
[ "${failures:-0}" -gt 0 ] && ok "failed commits counted ($failures)" || bad "no failed commit counted"
grep -q "store: .*SQLITE_FULL" "$work/serve.log" && ok "logged: $(grep -m1 -o 'store: .*SQLITE_FULL)' "$work/serve.log")" \
  || bad "no store error in the log"
queued=$(metric urbantoll_store_queued_rows)
echo "  fixes waiting in the store: $queued"
sleep 2
rm -f "$mnt/filler"
for _ in $(seq 100); do [ "$(health)" = 200 ] && break; sleep 0.1; done
[ "$(health)" = 200 ] && ok "space freed: healthy again" || bad "still unhealthy after freeing space"
grep -q "recovered" "$work/serve.log" && ok "logged: $(grep -m1 -o 'commits recovered.*' "$work/serve.log")" || bad "no recovery line"

replay_rc=0
wait "$replay_pid" || replay_rc=$?
replay_pid=""
json=$(tail -1 "$work/replay.out")
echo "  replay: $json"
lost=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["lost"])' "$json" 2> /dev/null || echo -1)
[ "$replay_rc" -eq 0 ] && [ "$lost" -eq 0 ] && ok "every epoch answered (lost 0)" || bad "replay rc $replay_rc, lost $lost"
echo "  server: published $(metric urbantoll_fixes_published_total) fixes ($(metric urbantoll_fixes_publish_failed_total) failed), stored $(metric urbantoll_fixes_stored_total), duplicates $(metric urbantoll_fixes_store_duplicates_total)"
stop_bounded "$server_pid" || bad "server did not stop cleanly"
server_pid=""
total=$(sqlite3 "$mnt/fixes.db" "select count(*) from fixes")
distinct=$(sqlite3 "$mnt/fixes.db" "select count(*) from (select distinct vehicle, seq from fixes)")
[ "$total" -eq $((vehicles * per_vehicle)) ] && [ "$distinct" -eq "$total" ] &&
  ok "$total rows stored, each once" || bad "$total rows ($distinct distinct), want $((vehicles * per_vehicle))"
[ "$(sqlite3 "$mnt/fixes.db" "pragma integrity_check")" = ok ] && ok "integrity check ok" || bad "integrity check failed"
[ "$fail" -eq 0 ] && echo "e2e_store_full: a full disk delayed the fixes, lost none" || exit 1
