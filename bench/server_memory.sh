#!/usr/bin/env bash
# Server memory per tracked vehicle (issue 3 target: <= 4 KiB per vehicle with 100k vehicles).
# For each N: a fresh `urbantoll serve` (default track mode), baseline VmRSS once it is idle and
# the replay has matched (0 vehicles), then `urbantoll replay --vehicles N --limit K` (K epochs per
# vehicle, hidden replay option), wait until the server has stored every fix, read VmRSS again.
# (RSS after - RSS baseline) / N includes everything the server keeps per vehicle: the
# PositionEngine + registry entry, the epoch reader's per-instance state (Fast DDS keeps an
# instance per key, keep-last 2000 history) and the PositionFix writer's per-instance history
# (keep-last 100), the SQLite page cache growth, and allocator slack.
#
# Env: URBANTOLL_BIN, DOMAIN (91, 90-99 only), SIZES ("1000 10000 100000"), EPOCHS (3 per vehicle),
# REPLAY_TIMEOUT (240 s per size; per_vehicle_B is over the vehicles tracked when it stopped),
# SPEED (replay --speed, max), REPLAY_ARGS (e.g. --stagger), SERVE_ARGS (extra serve options).
# At --speed max the whole fleet arrives as one burst and the RSS also holds the burst's buffers
# (DDS history, shard queues) at their peak; the steady-state figure of the issue comes from a
# paced, staggered run: SPEED=0.04 REPLAY_ARGS=--stagger EPOCHS=2 SIZES=100000 (4000 epochs/s).
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
bin=${URBANTOLL_BIN:-$here/build/bin/urbantoll}
domain=${DOMAIN:-91}
sizes=${SIZES:-"1000 10000 100000"}
epochs=${EPOCHS:-3}
replay_timeout=${REPLAY_TIMEOUT:-240}
source "$here/bench/lib_service_bench.sh.inc"  # data paths, domain check, $work, cleanup

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
rss_kib() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status"; }
metric() { curl -s "http://127.0.0.1:$1/metrics" | awk -v m="$2" '$1 == m {print $2}'; }

printf '%-8s %8s %12s %12s %12s %14s %s\n' vehicles epochs rss0_KiB rss_KiB delta_KiB per_vehicle_B tracked/stored
for n in $sizes; do
  port=$(free_port)
  rm -f "$work"/m.db*
  "$bin" serve --domain "$domain" --db "$work/m.db" --metrics-port "$port" --duration 600 \
    --nav "${nav}" ${SERVE_ARGS:-} >"$work/serve.out" 2>"$work/serve.err" &
  server_pid=$!
  sleep 2
  rss0=$(rss_kib "$server_pid")
  start=$(date +%s)
  # Bounded: with 100k vehicles new instances arrived at only ~160/s here; after REPLAY_TIMEOUT
  # the replay is stopped and the RSS is divided by the vehicles actually tracked.
  timeout -k 10 -s INT "$replay_timeout" "$bin" replay --source "$obs" --vehicles "$n" --limit "$epochs" \
    --speed "${SPEED:-max}" ${REPLAY_ARGS:-} --domain "$domain" --wait-fixes 120 >"$work/replay.out" 2>"$work/replay.err" || true
  want=$((n * epochs))
  for _ in $(seq 1 100); do  # the store commits every 100 ms
    [[ $(metric "$port" urbantoll_fixes_stored_total) -ge $(metric "$port" urbantoll_fixes_published_total) ]] \
      2>/dev/null && break
    sleep 0.2
  done
  sleep 1
  rss=$(rss_kib "$server_pid")
  tracked=$(metric "$port" urbantoll_vehicles_tracked)
  stored=$(metric "$port" urbantoll_fixes_stored_total)
  stop_bounded "$server_pid" 15 || true  # SIGKILL after 15 s (teardown hang seen once)
  server_pid=""
  fastdds shm clean >/dev/null 2>&1 || true
  delta=$((rss - rss0))
  printf '%-8s %8s %12s %12s %12s %14s %s\n' "$n" "$want" "$rss0" "$rss" "$delta" \
    $((delta * 1024 / (tracked > 0 ? tracked : 1))) \
    "$tracked/$stored ($(($(date +%s) - start)) s; replay: $(tail -1 "$work/replay.out"))"
done
