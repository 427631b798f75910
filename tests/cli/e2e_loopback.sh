#!/usr/bin/env bash
# End to end over Fast DDS on loopback: `urbantoll serve` + `urbantoll replay` of the Hong Kong
# drive give the same fixes as `urbantoll solve` on the same input, none lost, all stored, counted
# on /metrics. Usage: e2e_loopback.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
hk=$data/urbannav-hk-tst-2019-drive
nav=$hk/hksc1180.19n,$hk/hksc1180.19b
domain=46
server_test_scratch  # $work, $server_pid, $port; cleaned up on exit

"$bin/urbantoll" solve --quiet --obs "$hk/COM3_190428_124409.obs" --nav "$nav" --out "$work/solve.csv"
"$bin/urbantoll" serve --domain $domain --db "$work/db" --metrics-port "$port" --duration 120 > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 50); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done

timeout 60 "$bin/urbantoll" replay --domain $domain --settle 2 --source "$hk/COM3_190428_124409.obs" --nav "$nav" \
  --out "$work/replay.csv" --wait-fixes 20 > "$work/replay.out" 2> "$work/replay.err" ||
  { cat "$work/replay.err"; exit 1; }
json=$(tail -1 "$work/replay.out")
echo "  replay: $json"
field() { python3 -c 'import json,sys; print(json.loads(sys.argv[1])[sys.argv[2]])' "$json" "$1"; }
epochs=$(($(wc -l < "$work/solve.csv") - 1))
[ "$(field published)" -eq "$epochs" ] && ok "published $epochs epochs" || bad "published $(field published), want $epochs"
[ "$(field fixes_received)" -eq "$epochs" ] && ok "received $epochs fixes" || bad "received $(field fixes_received) fixes"
[ "$(field lost)" -eq 0 ] && ok "0 lost" || bad "lost $(field lost)"

# Same rows as solve: time, status, position to 1 mm.
if same_fixes "$work/solve.csv" "$work/replay.csv"; then ok "fixes identical to solve (status, position to 1e-3 m)"; else bad "fixes differ from solve"; fi

metrics=$(curl -sf "http://127.0.0.1:$port/metrics")
counter() { awk -v n="$1" '$1 == n {print $2}' <<< "$metrics"; }
for name in urbantoll_epochs_received_total urbantoll_fixes_published_total; do
  v=$(counter $name)
  [ "${v:-0}" -eq "$epochs" ] && ok "/metrics $name $v" || bad "/metrics $name ${v:-missing}, want $epochs"
done
# Every ephemeris record the replay published reached the server (records that share an issue
# of data but not a toe were once replaced in the writer before delivery: 456 of 559 arrived).
v=$(counter urbantoll_ephemerides_total)
sent=$(sed -n 's/^replay: published \([0-9]*\) ephemerides.*/\1/p' "$work/replay.err")
[ -n "$sent" ] && [ "${v:-0}" -eq "$sent" ] && ok "/metrics urbantoll_ephemerides_total $v of $sent published" ||
  bad "/metrics urbantoll_ephemerides_total ${v:-missing}, replay published ${sent:-?}"

stop_bounded "$server_pid" || bad "server did not stop cleanly on SIGTERM"  # flushes the store
server_pid=""
rows=$(sqlite3 "$work/db" "select count(*) from fixes")
[ "$rows" -eq "$epochs" ] && ok "$rows rows in the SQLite store" || bad "$rows rows in the store, want $epochs"
[ "$fail" -eq 0 ] || { echo "server log:"; tail -20 "$work/serve.log"; exit 1; }
echo "e2e_loopback: fixes over DDS identical to solve"
