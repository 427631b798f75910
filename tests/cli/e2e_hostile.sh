#!/usr/bin/env bash
# Hostile inputs end to end: a second DDS participant (tests/interop/hostile_publisher.c, Cyclone DDS,
# types from the same IDL) and `urbantoll replay` abuse `urbantoll serve` on loopback, one group of
# checks per row of the hostile-input issue: store latency, one vehicle's times poisoning the
# fleet, sequence 2^64-1 under another vehicle's id, a sequence restart, forged satellite positions,
# bad time stamps and weeks, ids that forge log lines, a flood of ids against the vehicle limit,
# memory and fix instances after a large eviction, a corrupt database.
# Usage: e2e_hostile.sh BIN_DIR DATA_DIR (BIN_DIR holds urbantoll and hostile_publisher).
# Opt-in: HOSTILE_SCALE=200000 runs the vehicle-limit group at that size with the default
# --max-vehicles (a few minutes, ~1 GB). HOSTILE_EVICT=N sets the eviction flood (default 10000).
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
here=$(cd "$(dirname "$0")" && pwd)
hk=$data/urbannav-hk-tst-2019-drive
obs=$hk/COM3_190428_124409.obs
nav=$hk/hksc1180.19n,$hk/hksc1180.19b
U=$bin/urbantoll
H=$bin/hostile_publisher
scale=${HOSTILE_SCALE:-0}
evict_n=${HOSTILE_EVICT:-10000}
for f in "$U" "$H"; do
  [ -x "$f" ] || { echo "e2e_hostile: $f not built (Cyclone DDS missing?)" >&2; exit 1; }
done
command -v sqlite3 > /dev/null || { echo "e2e_hostile: sqlite3 not installed" >&2; exit 1; }

work=$(mktemp -d)
server_pid=""
bg_pids=()
cleanup() {
  for p in "${bg_pids[@]}"; do kill "$p" 2> /dev/null || true; done
  if [ -n "$server_pid" ]; then stop_bounded "$server_pid" || true; fi
  fastdds shm clean > /dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
check() {  # check CONDITION-RESULT(0/1) TEXT
  if [ "$1" = 0 ]; then ok "$2"; else bad "$2"; fi
}

# Cyclone: UDP on 127.0.0.1, unicast discovery. A server whose default transports do not reach it
# (one without --interfaces: UDPv4 announced on the non-loopback address only) gets a complete
# profiles file as in cyclone_interop.sh, with the built-in QoS of that server.
source "$here/../interop/loopback_env.sh" "$work"
unset FASTRTPS_DEFAULT_PROFILES_FILE
profile_args=()
if ! "$U" serve --help 2>&1 | grep -q -- '--interfaces'; then
  python3 - "$work/fastdds.xml" "$work/server_profiles.xml" <<'PY'
import sys
src = open(sys.argv[1]).read()
src = src.replace('profile_name="loopback_peers" is_default_profile="true"', 'profile_name="urbantoll_participant"')
def reader(name, durability, history, inst, per):
    return f'''
  <data_reader profile_name="{name}">
    <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>{durability}</kind></durability></qos>
    <topic><historyQos>{history}</historyQos>
      <resourceLimitsQos><max_samples>-1</max_samples><max_instances>{inst}</max_instances><max_samples_per_instance>{per}</max_samples_per_instance><allocated_samples>256</allocated_samples></resourceLimitsQos></topic>
  </data_reader>'''
endpoints = (reader("urbantoll_epoch_reader", "VOLATILE", "<kind>KEEP_LAST</kind><depth>2000</depth>", 200000, 2000)
  + reader("urbantoll_ephemeris_reader", "TRANSIENT_LOCAL", "<kind>KEEP_ALL</kind>", 20000, 16)
  + reader("urbantoll_ionosphere_reader", "TRANSIENT_LOCAL", "<kind>KEEP_ALL</kind>", 1000, 16) + '''
  <data_writer profile_name="urbantoll_fix_writer">
    <qos><reliability><kind>RELIABLE</kind></reliability><durability><kind>VOLATILE</kind></durability></qos>
    <topic><historyQos><kind>KEEP_LAST</kind><depth>1000</depth></historyQos>
      <resourceLimitsQos><max_samples>-1</max_samples><max_instances>200000</max_instances><max_samples_per_instance>1000</max_samples_per_instance><allocated_samples>20000</allocated_samples></resourceLimitsQos></topic>
    <historyMemoryPolicy>DYNAMIC_REUSABLE</historyMemoryPolicy>
  </data_writer>
''')
open(sys.argv[2], 'w').write(src.replace('</profiles>', endpoints + '</profiles>'))
PY
  profile_args=(--profile "$work/server_profiles.xml")
  echo "e2e_hostile: this server has no --interfaces: loopback participant profile for Cyclone DDS"
fi

domain=0 port=0 slog=""
start_server() {  # start_server NAME DOMAIN [serve options...]: 0 when /metrics answers
  local name=$1
  domain=$2
  shift 2
  port=$(free_port)
  slog=$work/$name.err
  "$U" serve --domain "$domain" --db "$work/$name.db" --metrics-port "$port" "${profile_args[@]}" --duration 300 "$@" \
    > "$work/$name.out" 2> "$slog" &
  server_pid=$!
  for _ in $(seq 100); do
    curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && return 0
    kill -0 "$server_pid" 2> /dev/null || break
    sleep 0.1
  done
  bad "$name: server did not start: $(tail -2 "$slog" | tr '\n' ' ')"
  stop_bounded "$server_pid" > /dev/null 2>&1 || true
  server_pid=""
  return 1
}
stop_server() {
  local rc=0
  stop_bounded "$server_pid" || rc=$?
  server_pid=""
  fastdds shm clean > /dev/null 2>&1 || true
  [ "$rc" = 0 ] || bad "server exit status $rc: $(tail -3 "$slog" | tr '\n' ' ')"
}
metrics() { curl -sf "http://127.0.0.1:$port/metrics"; }
reason() {  # reason LABEL: that rejection counter (0 when absent)
  metrics | awk -v r="reason=\"$1\"" 'index($0, "urbantoll_epochs_rejected_total{" r "}") == 1 {v = $2} END {print v + 0}'
}
counter() {  # counter NAME: an unlabelled metric (0 when absent)
  metrics | awk -v n="$1" '$1 == n {v = $2} END {print v + 0}'
}
rejections() { metrics | awk '/^urbantoll_epochs_rejected_total\{/ && $2 != 0 {printf "%s ", $0}'; }
hostile() {  # hostile OUT MODE [options...]: the tool against the current server
  local out=$1 mode=$2
  shift 2
  timeout 120 "$H" --mode "$mode" --domain "$domain" --rinex "$obs" --match-timeout 20 "$@" > "$work/$out" 2> "$work/$out.err"
  local rc=$?
  [ "$rc" = 0 ] || bad "hostile_publisher --mode $mode exited $rc: $(tail -2 "$work/$out.err" | tr '\n' ' ')"
  return "$rc"
}
fixfield() {  # fixfield OUT KEY: from the tool's "hostile: fixes F none=.." line (F for KEY=fixes)
  awk -v k="$2" '/^hostile: fixes / {if (k == "fixes") print $3; else for (i = 4; i <= NF; ++i) {split($i, a, "="); if (a[1] == k) print a[2]}}' "$work/$1"
}
replay() {  # replay OUT [options...]: urbantoll replay of the drive; the JSON line goes to OUT
  local out=$1
  shift
  timeout 90 "$U" replay --domain "$domain" --source "$obs" --nav "$nav" "$@" > "$work/$out" 2> "$work/$out.err"
}
json() {  # json OUT KEY
  python3 -c 'import json,sys
try: print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])
except Exception: print(-1)' "$work/$1" "$2"
}
wait_metric() {  # wait_metric NAME MIN SECONDS: until the counter reaches MIN
  local i
  for i in $(seq $(($3 * 10))); do
    [ "$(counter "$1")" -ge "$2" ] && return 0
    sleep 0.1
  done
  return 1
}
rows() {  # rows DB VEHICLE
  timeout 5 sqlite3 "$1" "select count(*) from fixes where vehicle = '$2'" 2> /dev/null || echo -1
}
rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$server_pid/status" 2> /dev/null || echo 0; }

# ---- 1. store latency, sequence restart, sequence 2^64-1 (domain 71) -------------------------------
echo "[store, seq-restart, max-seq] domain 71"
if start_server g1 71 --nav "$nav"; then
  db=$work/g1.db
  # 20 epochs at 5/s: every row committed while the server runs, at most ~1 s after its fix.
  replay store.json --id-prefix store --vehicles 1 --speed 5 --limit 20 --wait-fixes 10
  n=-1
  for _ in $(seq 30); do
    n=$(rows "$db" store-0001)
    [ "$n" = 20 ] && break
    sleep 0.1
  done
  check "$([ "$n" = 20 ] && echo 0)" "store: 20 epochs at 5/s -> $n of 20 rows in the database within 3 s of the last fix (fixes received $(json store.json fixes_received))"
  cols=$(timeout 5 sqlite3 "$db" "select group_concat(name || ':' || pk, ' ') from pragma_table_info('fixes')" 2> /dev/null)
  check "$([[ " $cols " == *" vehicle:1 "* && " $cols " == *" time_ns:2 "* && " $cols " == *" seq:0 "* ]] && echo 0)" \
    "store: fixes key (vehicle, time_ns) with a seq column (columns: $cols)"

  # A reboot: epochs 1..10 with seq 1..10, then epochs 11..20 with seq 1..10 again.
  restarts0=$(counter urbantoll_sequence_restarts_total)
  ooo0=$(reason out_of_order) dup0=$(reason duplicate) fx0=$(counter urbantoll_fixes_published_total)
  hostile restart.out seq-restart --vehicle reboot-0001 --count 10 --rate 50 --fixes 3
  wait_metric urbantoll_fixes_published_total $((fx0 + 20)) 3
  fixes=$(($(counter urbantoll_fixes_published_total) - fx0))
  check "$([ "$fixes" = 20 ] && echo 0)" "seq-restart: $fixes of 20 epochs positioned ($(fixfield restart.out fixes) fixes back; out_of_order +$(($(reason out_of_order) - ooo0)), duplicate +$(($(reason duplicate) - dup0)))"
  restarts=$(($(counter urbantoll_sequence_restarts_total) - restarts0))
  check "$([ "$restarts" -ge 1 ] && echo 0)" "seq-restart: urbantoll_sequence_restarts_total +$restarts (want >= 1)"

  # The real vehicle real-0001 (replay, partition real-0001) publishes 40 epochs at 4/s; meanwhile
  # a second participant sends one sample under its id, seq 2^64-1, carrying epoch 30 of the drive.
  wm0=$(reason writer_mismatch)
  recv0=$(counter urbantoll_epochs_received_total)
  replay maxseq.json --id-prefix real --vehicles 1 --speed 4 --limit 40 --wait-fixes 5 &
  rp=$!
  bg_pids+=("$rp")
  wait_metric urbantoll_epochs_received_total $((recv0 + 5)) 20 || bad "max-seq: the real vehicle's epochs did not arrive"
  hostile maxseq.out max-seq --vehicle real-0001 --epoch 30
  wait "$rp"
  pub=$(json maxseq.json published) got=$(json maxseq.json fixes_received)
  check "$([ "$pub" -gt 0 ] && [ "$got" = "$pub" ] && echo 0)" "max-seq: the real vehicle positioned throughout: $got fixes of $pub epochs ($(rejections))"
  wm=$(($(reason writer_mismatch) - wm0))
  check "$([ "$wm" = 1 ] && echo 0)" "max-seq: writer_mismatch +$wm (want 1)"
  stop_server
  n=$(rows "$db" reboot-0001)
  check "$([ "$n" = 20 ] && echo 0)" "seq-restart: $n of 20 rows stored after the server stopped (same seq, another time)"
fi

# ---- 2. a new vehicle sends epochs a day ahead of each other (domain 72) --------------------------
echo "[future-vehicle] domain 72"
if start_server g2 72 --nav "$nav"; then
  tw0=$(reason time_out_of_window)
  recv0=$(counter urbantoll_epochs_received_total)
  replay old.json --id-prefix old --vehicles 1 --speed 4 --limit 48 --wait-fixes 5 &
  rp=$!
  bg_pids+=("$rp")
  wait_metric urbantoll_epochs_received_total $((recv0 + 8)) 20 || bad "future-vehicle: the old vehicle's epochs did not arrive"
  # future-0001: epochs 1..3 of the drive, epoch k shifted k x 86000 s.
  hostile future.out future-vehicle --vehicle future-0001 --shift 86000 --count 3 --fixes 2
  wait "$rp"
  pub=$(json old.json published) got=$(json old.json fixes_received)
  check "$([ "$pub" -gt 0 ] && [ "$got" = "$pub" ] && echo 0)" "future-vehicle: a vehicle running before it: $got fixes of $pub epochs"
  replay new.json --id-prefix new --vehicles 1 --limit 20 --wait-fixes 10
  got=$(json new.json fixes_received)
  check "$([ "$got" = 20 ] && echo 0)" "future-vehicle: a new vehicle after it: $got fixes of 20 epochs"
  tw=$(($(reason time_out_of_window) - tw0))
  check "$([ "$tw" = 0 ] && echo 0)" "future-vehicle: time_out_of_window +$tw for the other vehicles (want 0; its own $(fixfield future.out fixes) fixes of 3)"
  stop_server
fi

# ---- 3. forged satellite positions around London, the North Pole, 5000 km up (domains 73, 74) -----
targets=("london:51.5,-0.12,50" "pole:90,0,0" "up5000km:22.3,114.17,5e6")
for phase in nav no-nav; do
  if [ "$phase" = nav ]; then
    echo "[forged-positions] domain 73, server with --nav (broadcast ephemerides of the forged PRNs)"
    start_server g3 73 --nav "$nav" || continue
  else
    echo "[forged-positions] domain 74, server without ephemerides"
    start_server g4 74 || continue
  fi
  for t in "${targets[@]}"; do
    name=${t%%:*} where=${t#*:}
    imp0=$(reason implausible_satellite)
    hostile "forged-$phase-$name.out" forged-positions --vehicle "forged-$name" --target "$where" --first 100 \
      --count 5 --fixes 2 --print-fixes
    valid=$(fixfield "forged-$phase-$name.out" valid) fixes=$(fixfield "forged-$phase-$name.out" fixes)
    statuses=$(grep '^hostile: fixes' "$work/forged-$phase-$name.out" | cut -d' ' -f3-)
    first=$(grep -m1 '^fix ' "$work/forged-$phase-$name.out" | awk '{print $6, $7, $8}')
    check "$([ "$valid" = 0 ] && echo 0)" "forged $name ($where), $phase: no valid fix (fixes $statuses${first:+; first: $first})"
    imp=$(($(reason implausible_satellite) - imp0))
    if [ "$phase" = nav ]; then
      check "$([ "$imp" = 5 ] && [ "$fixes" = 0 ] && echo 0)" "forged $name, $phase: implausible_satellite +$imp of 5, $fixes fixes"
    elif [ "$name" = up5000km ]; then
      failed=$(fixfield "forged-$phase-$name.out" failed)
      check "$([ "$fixes" -gt 0 ] && [ "$failed" = "$fixes" ] && echo 0)" "forged $name, $phase: every fix failed (height out of range): $failed of $fixes"
    else
      unchecked=$(fixfield "forged-$phase-$name.out" unchecked)
      check "$([ "$fixes" -gt 0 ] && [ "$unchecked" = "$fixes" ] && echo 0)" "forged $name, $phase: status capped at unchecked: $unchecked of $fixes"
    fi
  done
  stop_server
done

# ---- 4. bad stamps, bad weeks, ids that forge log lines (domain 75) -------------------------------
echo "[bad-stamp, bad-week, evil-ids] domain 75"
if start_server g5 75 --nav "$nav"; then
  replay legit.json --id-prefix legit --vehicles 1 --limit 5 --wait-fixes 10
  [ "$(json legit.json fixes_received)" = 5 ] || bad "a legitimate vehicle first: $(json legit.json fixes_received) of 5 fixes"
  tracked0=$(counter urbantoll_vehicles_tracked)
  bt0=$(reason bad_time) tw0=$(reason time_out_of_window)
  hostile stamp.out bad-stamp --prefix stamp- --count 1 --fixes 2
  bt=$(($(reason bad_time) - bt0))
  check "$([ "$bt" = 2 ] && [ "$(fixfield stamp.out fixes)" = 0 ] && echo 0)" \
    "bad-stamp: week -1 with stamp -1e9 and 1e15: bad_time +$bt of 2, $(fixfield stamp.out fixes) fixes"
  tracked=$(counter urbantoll_vehicles_tracked)
  check "$([ "$tracked" = "$tracked0" ] && echo 0)" "bad-stamp: vehicles tracked $tracked0 -> $tracked (unchanged)"

  bt0=$(reason bad_time) tw0=$(reason time_out_of_window)
  hostile week.out bad-week --prefix week- --count 3 --fixes 2
  bt=$(($(reason bad_time) - bt0)) tw=$(($(reason time_out_of_window) - tw0))
  # week 0 is before week 1024: bad_time; 10000 and +520 weeks lie beyond the server clock + window.
  check "$([ "$((bt + tw))" = 9 ] && [ "$bt" -ge 3 ] && [ "$(fixfield week.out fixes)" = 0 ] && echo 0)" \
    "bad-week: week 0 / 10000 / +520 x 3 epochs: bad_time +$bt, time_out_of_window +$tw (9 in all, >= 3 bad_time), $(fixfield week.out fixes) fixes"
  tracked1=$(counter urbantoll_vehicles_tracked)
  check "$([ "$tracked1" = "$tracked" ] && echo 0)" "bad-week: vehicles tracked $tracked -> $tracked1 (rejected epochs add no vehicle)"

  bid0=$(reason bad_vehicle_id)
  hostile evil.out evil-ids --gap 1.5 --fixes 1
  bid=$(($(reason bad_vehicle_id) - bid0))
  sleep 0.5
  check "$([ "$bid" = 2 ] && echo 0)" "evil-ids: bad_vehicle_id +$bid of 2"
  stop_server
  forged=$(grep -c '^INFO forged line' "$slog")
  check "$([ "$forged" = 0 ] && echo 0)" "evil-ids: no log line starting with the forged text ($forged)"
  check "$(grep -qi 'veh\\x0aINFO forged line' "$slog" && echo 0)" \
    "evil-ids: the newline id logged escaped: $(grep -i -m1 -o '.\{0,20\}veh\\x0a[^"]*' "$slog" || grep -m1 -A1 'veh$' "$slog" | tr '\n' '|')"
  esc=$(grep -c $'\x1b' "$slog")
  check "$([ "$esc" = 0 ] && grep -qi '\\x1b\[31mred\\x1b\[0m' "$slog" && echo 0)" \
    "evil-ids: the ANSI id logged escaped (raw ESC lines: $esc)"
fi

# ---- 5. a flood of ids against the vehicle limit, then a legitimate vehicle (domain 76) -----------
if [ "$scale" -gt 0 ]; then
  limit=$scale flood=$scale idle=60
  limit_args=()
  echo "[many-ids] domain 76, HOSTILE_SCALE=$scale, default --max-vehicles, --idle-timeout $idle"
else
  limit=100 flood=150 idle=3
  limit_args=(--max-vehicles "$limit")
  echo "[many-ids] domain 76, --max-vehicles $limit, $flood hostile ids, --idle-timeout $idle"
fi
if start_server g6 76 --nav "$nav" "${limit_args[@]}" --idle-timeout "$idle"; then
  vl0=$(reason vehicle_limit) rss0=$(rss_kb)
  ev0=$(counter urbantoll_vehicles_evicted_total) un0=$(counter urbantoll_fix_instances_unregistered_total)
  hostile many.out many-ids --prefix flood- --count "$flood" --rate 20000 --batch 1000 --ack-timeout 60
  # every flood sample taken and handled before the legitimate vehicle comes
  for _ in $(seq 600); do
    [ "$(counter urbantoll_epochs_received_total)" -ge "$flood" ] && break
    sleep 0.1
  done
  tracked=$(counter urbantoll_vehicles_tracked) received=$(counter urbantoll_epochs_received_total) peak=$(rss_kb)
  echo "       flood: $(head -1 "$work/many.out"); received $received, tracked $tracked, vehicle_limit +$(($(reason vehicle_limit) - vl0)), dds_samples_rejected $(counter urbantoll_dds_samples_rejected_total)"
  vl0=$(reason vehicle_limit) dr0=$(counter urbantoll_dds_samples_rejected_total)
  replay legit1.json --id-prefix legit --vehicles 1 --limit 10 --wait-fixes 3
  got=$(json legit1.json fixes_received)
  vl=$(($(reason vehicle_limit) - vl0)) dr=$(($(counter urbantoll_dds_samples_rejected_total) - dr0))
  check "$([ "$got" = 0 ] && [ "$((vl + dr))" = 10 ] && echo 0)" \
    "many-ids: a new vehicle past the limit refused with a counter: $got fixes, vehicle_limit +$vl, dds_samples_rejected +$dr (want 10 counted)"
  check "$(grep -q 'vehicle_limit' "$slog" && echo 0)" "many-ids: vehicle_limit in the server log"
  for _ in $(seq $((idle * 10 + 100))); do
    [ "$(counter urbantoll_vehicles_tracked)" = 0 ] && break
    sleep 0.1
  done
  sleep 1
  ev=$(($(counter urbantoll_vehicles_evicted_total) - ev0)) un=$(($(counter urbantoll_fix_instances_unregistered_total) - un0))
  echo "       after eviction: tracked $(counter urbantoll_vehicles_tracked), evicted $ev, fix instances unregistered $un; VmRSS before $((rss0 / 1024)) MB, after the flood $((peak / 1024)) MB, after eviction $(($(rss_kb) / 1024)) MB"
  check "$([ "$ev" = "$tracked" ] && [ "$un" = "$ev" ] && echo 0)" "many-ids: the $tracked admitted ids evicted ($ev), every fix instance unregistered ($un)"
  replay legit2.json --id-prefix legit --vehicles 1 --limit 10 --wait-fixes 10
  got=$(json legit2.json fixes_received)
  check "$([ "$got" = 10 ] && echo 0)" "many-ids: after --idle-timeout $idle evicted the flood, the legitimate vehicle positioned: $got of 10"
  stop_server
fi

# ---- 6. fix instances and memory after a large eviction (domain 77) -------------------------------
echo "[eviction] domain 77, $evict_n ids, --idle-timeout 3"
if start_server g7 77 --nav "$nav" --idle-timeout 3; then
  rss0=$(rss_kb)
  ev0=$(counter urbantoll_vehicles_evicted_total) un0=$(counter urbantoll_fix_instances_unregistered_total)
  fx0=$(counter urbantoll_fixes_published_total)
  hostile evict.out many-ids --prefix evict- --count "$evict_n" --rate 20000 --batch 1000 --ack-timeout 60 &
  hp=$!
  bg_pids+=("$hp")
  peak=$rss0
  for _ in $(seq 600); do  # sample RSS until every epoch is answered
    r=$(rss_kb)
    [ "$r" -gt "$peak" ] && peak=$r
    kill -0 "$hp" 2> /dev/null || [ "$(($(counter urbantoll_fixes_published_total) - fx0))" -lt "$evict_n" ] || break
    sleep 0.1
  done
  wait "$hp" || true
  fixes=$(($(counter urbantoll_fixes_published_total) - fx0))
  for _ in $(seq 150); do
    r=$(rss_kb)
    [ "$r" -gt "$peak" ] && peak=$r
    [ "$(counter urbantoll_vehicles_tracked)" = 0 ] && break
    sleep 0.1
  done
  sleep 2
  rss1=$(rss_kb)
  ev=$(($(counter urbantoll_vehicles_evicted_total) - ev0)) un=$(($(counter urbantoll_fix_instances_unregistered_total) - un0))
  echo "       VmRSS before $((rss0 / 1024)) MB, peak $((peak / 1024)) MB, after eviction $((rss1 / 1024)) MB; fixes $fixes, evicted $ev, unregistered $un"
  check "$([ "$ev" = "$evict_n" ] && [ "$un" = "$fixes" ] && [ "$fixes" = "$evict_n" ] && echo 0)" \
    "eviction: $ev of $evict_n evicted, fix instances unregistered $un = vehicles with fixes $fixes"
  # Memory returned: the eviction gives back at least half of what the flood took.
  check "$([ "$((peak - rss1))" -ge "$(((peak - rss0) / 2))" ] && [ "$peak" -gt "$rss0" ] && echo 0)" \
    "eviction: memory returned: RSS fell $(((peak - rss1) / 1024)) MB of the $(((peak - rss0) / 1024)) MB the flood took (want >= half)"
  stop_server
fi

# ---- 7. a database whose middle pages are corrupt (domain 78) -------------------------------------
echo "[corrupt database] domain 78"
cdb=$work/damaged.db
if [ -s "$work/g1.db" ]; then cp "$work/g1.db" "$cdb"; else sqlite3 "$cdb" "create table fixes(vehicle text)"; fi
# Grow it to a few hundred pages (copies of its rows under other vehicle ids), then garbage over
# the middle third.
python3 - "$cdb" <<'PY'
import sqlite3, sys
c = sqlite3.connect(sys.argv[1])
c.execute("pragma journal_mode=delete")
cols = [r[1] for r in c.execute("pragma table_info(fixes)")]
n = c.execute("select count(*) from fixes").fetchone()[0]
if n == 0:
    c.execute("create table pad(x)")
    c.executemany("insert into pad values (randomblob(400))", [()] * 3000)
else:
    sel = ", ".join("vehicle || '-c' || ?" if x == "vehicle" else x for x in cols)
    for k in range(max(1, 3000 // n)):
        c.execute(f"insert into fixes ({', '.join(cols)}) select {sel} from fixes where vehicle not like '%-c%'", (k,))
c.commit()
c.close()
PY
psize=$(sqlite3 "$cdb" "pragma page_size") pages=$(sqlite3 "$cdb" "pragma page_count")
dd if=/dev/urandom of="$cdb" bs="$psize" seek=$((pages / 3)) count=$((pages / 3)) conv=notrunc status=none
sum0=$(md5sum < "$cdb")
t0=$(date +%s.%N)
timeout 20 "$U" serve --domain 78 --db "$cdb" --metrics-port 0 "${profile_args[@]}" --duration 6 > "$work/corrupt.out" 2> "$work/corrupt.err"
crc=$?
el=$(python3 -c "import sys; print(f'{float(sys.argv[2]) - float(sys.argv[1]):.1f}')" "$t0" "$(date +%s.%N)")
msg=$(grep -i -m1 corrupt "$work/corrupt.err")  # (the path itself has no "corrupt" in it)
check "$([ "$crc" != 0 ] && [ "${el%.*}" -lt 5 ] && echo 0)" "corrupt db ($pages pages, $((pages / 3)) overwritten): serve exit status $crc after $el s (want non-zero within 5 s)"
check "$([[ -n $msg && $msg == *"$cdb"* ]] && echo 0)" "corrupt db: message names the corruption and the path: ${msg:-$(tail -1 "$work/corrupt.err")}"
check "$([ "$(md5sum < "$cdb")" = "$sum0" ] && echo 0)" "corrupt db: file not written"

if [ "$fail" != 0 ]; then
  echo "e2e_hostile: FAILED"
  exit 1
fi
echo "e2e_hostile: all hostile inputs handled"
