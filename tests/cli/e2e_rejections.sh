#!/usr/bin/env bash
# End to end over Fast DDS on loopback: `urbantoll replay --inject KIND` publishes bad samples and
# the server's /metrics shows each rejection counter; the good epochs are still positioned.
# The server runs with an allow-list: a vehicle not on it is rejected (unknown_vehicle) until the
# list is reloaded with SIGHUP; vehicles silent for --idle-timeout are evicted.
# Usage: e2e_rejections.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
hk=$data/urbannav-hk-tst-2019-drive
domain=47
server_test_scratch  # $work, $server_pid, $port; cleaned up on exit

# The allow-list: the vehicles of the injection runs (one each), with a comment and a blank line.
{
  echo "# admitted vehicles"
  for kind in duplicate out-of-order nan future; do echo "inj-$kind-0001"; done
  echo ""
  echo "inj-bad-id-0001   # its samples carry a malformed id instead"
} > "$work/allow.txt"
# A malformed list is refused at start, naming the file and line.
printf 'ok-1\nnot valid!\n' > "$work/broken.txt"
if "$bin/urbantoll" serve --domain $domain --db "$work/db0" --metrics-port 0 --allow-list "$work/broken.txt" \
  > /dev/null 2> "$work/broken.err"; then bad "serve started with a malformed allow-list"
elif grep -q "broken.txt:2" "$work/broken.err"; then ok "malformed allow-list refused: $(tail -1 "$work/broken.err")"
else bad "malformed allow-list: $(cat "$work/broken.err")"; fi
"$bin/urbantoll" serve --domain $domain --db "$work/db" --metrics-port "$port" --duration 120 \
  --allow-list "$work/allow.txt" --idle-timeout 3 > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 50); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done

metric() {  # metric REASON: the rejection counter's value
  curl -sf "http://127.0.0.1:$port/metrics" | awk -v r="reason=\"$1\"" 'index($0, "urbantoll_epochs_rejected_total{" r "}") == 1 {print $2}'
}

# kind of injection -> counter label
declare -A reason=([duplicate]=duplicate [out-of-order]=out_of_order [nan]=bad_range [bad-id]=bad_vehicle_id
  [future]=time_out_of_window)
for kind in duplicate out-of-order nan bad-id future; do
  label=${reason[$kind]}
  before=$(metric "$label")
  timeout 30 "$bin/urbantoll" replay --domain $domain --id-prefix "inj-$kind" --source "$hk/COM3_190428_124409.obs" \
    --nav "$hk/hksc1180.19n,$hk/hksc1180.19b" --limit 40 --inject "$kind" --inject-count 5 --wait-fixes 10 \
    > "$work/replay.out" 2> "$work/replay.err" || { bad "$kind: replay failed: $(tail -3 "$work/replay.err")"; continue; }
  json=$(tail -1 "$work/replay.out")
  after=$(metric "$label")
  received=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["fixes_received"])' "$json")
  if [ "$((after - before))" -eq 5 ]; then ok "$kind: $label +5"; else bad "$kind: $label went $before -> $after"; fi
  if [ "$received" -eq 40 ]; then ok "$kind: 40 good epochs positioned"; else bad "$kind: $received fixes, want 40 ($json)"; fi
done

counter() {  # counter NAME: an unlabelled metric's value
  curl -sf "http://127.0.0.1:$port/metrics" | awk -v n="$1" '$1 == n {print $2}'
}
stranger() {  # replays 20 epochs as vehicle stranger-0001; prints the fixes received
  timeout 30 "$bin/urbantoll" replay --domain $domain --id-prefix stranger --source "$hk/COM3_190428_124409.obs" \
    --nav "$hk/hksc1180.19n,$hk/hksc1180.19b" --limit 20 --wait-fixes "$1" > "$work/replay.out" 2> "$work/replay.err" ||
    { bad "stranger: replay failed: $(tail -3 "$work/replay.err")"; echo -1; return; }
  python3 -c 'import json,sys; print(json.loads(sys.argv[1])["fixes_received"])' "$(tail -1 "$work/replay.out")"
}
# Not on the list: every epoch rejected as unknown_vehicle, no fix, no state kept.
before=$(metric unknown_vehicle)
received=$(stranger 3)
after=$(metric unknown_vehicle)
if [ "$((after - before))" -eq 20 ] && [ "$received" -eq 0 ]; then ok "not on the allow-list: unknown_vehicle +20, 0 fixes"
else bad "not on the allow-list: unknown_vehicle $before -> $after, $received fixes"; fi
# A broken list on SIGHUP keeps the old one in force.
cp "$work/allow.txt" "$work/allow.good"
echo "not a valid id!" >> "$work/allow.txt"
kill -HUP "$server_pid"
sleep 0.5
if [ "$(counter urbantoll_allow_list_reload_errors_total)" = "1" ] && [ "$(counter urbantoll_allow_list_vehicles)" = "5" ]
then ok "SIGHUP with a malformed list: reload error counted, 5 vehicles still admitted"
else bad "SIGHUP with a malformed list: errors $(counter urbantoll_allow_list_reload_errors_total), vehicles $(counter urbantoll_allow_list_vehicles)"; fi
# Added to the list and reloaded: admitted.
cp "$work/allow.good" "$work/allow.txt"
echo "stranger-0001" >> "$work/allow.txt"
kill -HUP "$server_pid"
sleep 0.5
received=$(stranger 10)
if [ "$(counter urbantoll_allow_list_vehicles)" = "6" ] && [ "$received" -eq 20 ]; then ok "after SIGHUP: 6 admitted, stranger positioned (20 fixes)"
else bad "after SIGHUP: $(counter urbantoll_allow_list_vehicles) admitted, $received fixes"; fi
# Idle eviction: with --idle-timeout 3 every vehicle is gone a few seconds after the last epoch.
tracked=$(counter urbantoll_vehicles_tracked)
for _ in $(seq 80); do [ "$(counter urbantoll_vehicles_tracked)" = "0" ] && break; sleep 0.1; done
evicted=$(counter urbantoll_vehicles_evicted_total)
if [ "$(counter urbantoll_vehicles_tracked)" = "0" ] && [ "$evicted" -ge 5 ] && [ "$(counter urbantoll_fix_instances_unregistered_total)" = "$evicted" ]
then ok "idle vehicles evicted ($tracked tracked -> 0, evicted $evicted, fix instances unregistered)"
else bad "eviction: tracked $tracked -> $(counter urbantoll_vehicles_tracked), evicted $evicted, unregistered $(counter urbantoll_fix_instances_unregistered_total)"; fi
# An evicted vehicle that comes back starts afresh and is positioned again.
received=$(stranger 10)
if [ "$received" -eq 20 ]; then ok "evicted vehicle back: 20 fixes"; else bad "evicted vehicle back: $received fixes"; fi
[ "$fail" -eq 0 ] || { echo "server log:"; tail -20 "$work/serve.log"; exit 1; }
echo "e2e_rejections: all rejection counters seen"
