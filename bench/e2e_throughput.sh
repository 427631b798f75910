#!/usr/bin/env bash
# End-to-end throughput of `urbantoll serve` against a null subscriber in the same run (issue 3,
# docs/service-performance.md). For each fleet size N: server --null-sink (epochs taken with the
# same reader and QoS, only counted), then the real server in track and spp mode; each fed by
# `urbantoll replay --speed max` of the Hong Kong drive cloned to N vehicles. Then one paced run
# (200 vehicles x 1 Hz x speed 100 = 20k epochs/s offered) for the latency target.
#
# Env: URBANTOLL_BIN (build/bin/urbantoll), DOMAIN (90, 90-99 only; one server at a time), FLEETS ("50 200"), LIMIT (epochs per vehicle, 200), RUNS (1; 3 gives medians),
# PACED ("200:100", VEHICLES:SPEED list of paced track runs), PACED_LIMIT (epochs per vehicle in
# the paced runs, 300), WORKERS (2), SERVE_ARGS (extra `serve` options, e.g. "--workers 1"),
# STAGGER (1: paced runs spread the vehicles over the epoch interval, `replay --stagger`; 0: every
# vehicle's epoch k at once). FLEETS="" runs only the paced cases.
# Prints one line per run and a table; bounded by LIMIT (default run ~2-3 min on 2 cores).
# Besides wall-clock rates (which on a shared machine depend on what else runs), the CPU time the
# server and the replay spent per epoch (user + system, from /proc/PID/stat and getrusage):
# less sensitive to other load, and 1e6 / (us per epoch) is the rate one core would sustain.
set -euo pipefail

here=$(cd "$(dirname "$0")/.." && pwd)
bin=${URBANTOLL_BIN:-$here/build/bin/urbantoll}
domain=${DOMAIN:-90}
fleets=${FLEETS-"50 200"}  # FLEETS="" = paced runs only
limit=${LIMIT:-200}
runs=${RUNS:-1}
paced_limit=${PACED_LIMIT:-300}
paced=${PACED-"200:100"}  # PACED="" = no paced run
workers=${WORKERS:-2}
source "$here/bench/lib_service_bench.sh.inc"  # data paths, domain check, $work, cleanup

# SIGTERM, then SIGKILL after 15 s (tests/cli/lib_server.sh.inc): the server was seen to print
# its summary and then hang in its teardown (Fast DDS entities) after a run with lost fixes.
stop_server() {
  stop_bounded "$server_pid" 15 || true
  server_pid=""
  fastdds shm clean >/dev/null 2>&1 || true
}

free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
json() { python3 -c 'import json,sys; d=json.loads(sys.argv[1]); print(d[sys.argv[2]])' "$1" "$2"; }

# Stage latency means (ms) from /metrics: queue solve store end_to_end.
stage_means() {
  curl -s "http://127.0.0.1:$1/metrics" | python3 -c '
import sys, re
s = {}; c = {}
for line in sys.stdin:
    m = re.match(r"urbantoll_stage_latency_seconds_(sum|count)\{stage=\"(\w+)\"\} (\S+)", line)
    if m:
        (s if m.group(1) == "sum" else c)[m.group(2)] = float(m.group(3))
print(" ".join("%s=%.2fms" % (k, 1e3 * s[k] / c[k]) if c.get(k) else "%s=-" % k
               for k in ("queue", "solve", "store", "end_to_end")))'
}

tck=$(getconf CLK_TCK)
cpu_s() { awk -v t="$tck" '{printf "%.3f", ($14 + $15) / t}' "/proc/$1/stat"; }  # user+sys of a live PID

# run_once MODE(null|track|spp) VEHICLES SPEED LIMIT -> prints "rate lost p50 p99 stages"
run_once() {
  local mode=$1 n=$2 speed=$3 lim=$4
  local port
  port=$(free_port)
  local sargs=(serve --domain "$domain" --db "$work/fixes-$mode-$n.db" --metrics-port "$port"
    --workers "$workers" --duration 240)
  # shellcheck disable=SC2206
  [[ -n ${SERVE_ARGS:-} ]] && sargs+=($SERVE_ARGS)
  local wait_fixes=20
  if [[ $mode == null ]]; then
    sargs+=(--null-sink)
    wait_fixes=0
  else
    sargs+=(--mode "$mode")
  fi
  rm -f "$work"/fixes-*.db*
  "$bin" "${sargs[@]}" >"$work/serve.out" 2>"$work/serve.err" &
  server_pid=$!
  local line
  sleep 0.3
  local srv0 srv1 rep
  srv0=$(cpu_s "$server_pid")
  local rargs=()
  [[ $speed != max && ${STAGGER:-1} == 1 ]] && rargs+=(--stagger)
  line=$(/usr/bin/time -f "%U %S" -o "$work/replay.time" "$bin" replay --source "$obs" --nav "$nav" \
    --vehicles "$n" --limit "$lim" --speed "$speed" --domain "$domain" --wait-fixes "$wait_fixes" \
    "${rargs[@]}" 2>"$work/replay.err" | tail -1)
  srv1=$(cpu_s "$server_pid")
  rep=$(awk '{printf "%.3f", $1 + $2}' "$work/replay.time")
  local stages="-"
  [[ $mode != null ]] && stages=$(stage_means "$port")
  stop_server
  local published rate lost p50 p99
  published=$(json "$line" published)
  if [[ $mode == null ]]; then
    # Server side: epochs taken / (last take - first take).
    local got
    got=$(sed -n 's/^null-sink: epochs \([0-9]*\).*/\1/p' "$work/serve.out")
    rate=$(sed -n 's/^null-sink: .* s, \([0-9.]*\) epochs\/s/\1/p' "$work/serve.out")
    lost=$((published - got))
    p50=-
    p99=-
  else
    rate=$(json "$line" fixes_per_s)  # end to end: fixes back per second
    lost=$(json "$line" lost)
    p50=$(json "$line" latency_p50_ms)
    p99=$(json "$line" latency_p99_ms)
  fi
  local us_srv us_rep
  us_srv=$(python3 -c "import sys; print('%.1f' % ((float(sys.argv[2]) - float(sys.argv[1])) * 1e6 / max(1, int(sys.argv[3]))))" "$srv0" "$srv1" "$published")
  us_rep=$(python3 -c "import sys; print('%.1f' % (float(sys.argv[1]) * 1e6 / max(1, int(sys.argv[2]))))" "$rep" "$published")
  echo "$rate $lost $p50 $p99 $(json "$line" epochs_per_s) $published $us_srv $us_rep $stages"
  echo "  [$mode N=$n speed=$speed limit=$lim] $(cat "$work/serve.out" | tr '\n' ' ')" >&2
}

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }

declare -A rate lost p50 p99 pub stages cpu_srv cpu_rep
cases=()
for n in $fleets; do
  for mode in null track spp; do
    cases+=("$mode:$n:max:$limit")
  done
done
for pc in $paced; do  # VEHICLES:SPEED (the drive is 1 Hz: offered epochs/s = VEHICLES x SPEED)
  cases+=("track:${pc%%:*}:${pc##*:}:$paced_limit")
done

echo "# e2e_throughput: $(date -u +%FT%TZ), $(nproc) cores, runs $runs, limit $limit epochs/vehicle, workers $workers" >&2
for c in "${cases[@]}"; do
  IFS=: read -r mode n speed lim <<<"$c"
  rs=() ls=() as=() bs=() cs=() cr=()
  for ((r = 0; r < runs; ++r)); do
    read -r a b p q pubrate published us_s us_r st <<<"$(run_once "$mode" "$n" "$speed" "$lim")"
    echo "  run $((r + 1)): $mode N=$n speed=$speed: rate $a/s lost $b p50 $p p99 $q (publish $pubrate/s, $published published) CPU/epoch server ${us_s} us replay ${us_r} us $st" >&2
    rs+=("$a") ls+=("$b") as+=("$p") bs+=("$q") cs+=("$us_s") cr+=("$us_r")
    stages[$c]=$st
    pub[$c]=$published
  done
  rate[$c]=$(median "${rs[@]}")
  cpu_srv[$c]=$(median "${cs[@]}")
  cpu_rep[$c]=$(median "${cr[@]}")
  lost[$c]=$(median "${ls[@]}")
  if [[ $mode == null ]]; then p50[$c]=- p99[$c]=-; else
    p50[$c]=$(median "${as[@]}") p99[$c]=$(median "${bs[@]}")
  fi
done

echo
printf '%-6s %-5s %-6s %9s %10s %7s %8s %8s %9s %11s %11s  %s\n' mode N speed published epochs/s lost p50_ms p99_ms real/null srv_us/ep rep_us/ep stages
for c in "${cases[@]}"; do
  IFS=: read -r mode n speed lim <<<"$c"
  ratio=-
  null=${rate["null:$n:max:$limit"]:-}
  if [[ $mode != null && $speed == max && -n $null ]]; then
    ratio=$(python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "${rate[$c]}" "$null")
  fi
  printf '%-6s %-5s %-6s %9s %10s %7s %8s %8s %9s %11s %11s  %s\n' "$mode" "$n" "$speed" "${pub[$c]}" "${rate[$c]}" \
    "${lost[$c]}" "${p50[$c]}" "${p99[$c]}" "$ratio" "${cpu_srv[$c]}" "${cpu_rep[$c]}" "${stages[$c]}"
done
