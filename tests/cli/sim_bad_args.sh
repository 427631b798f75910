#!/usr/bin/env bash
# urbantoll sim refuses bad arguments and unsuitable navigation data with a clear message on
# stderr and a non-zero exit code (never a crash). Usage: sim_bad_args.sh BIN_DIR DATA_DIR
set -uo pipefail
bin=$1
data=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
nav=$data/rtklib-static-2005/brdc1820.10n
pass=0
fail=0
# expect_error NAME PATTERN CMD...: exit code 1..127 (no signal) and stderr matching PATTERN
expect_error() {
  local name=$1 pattern=$2
  shift 2
  local rc=0
  "$@" > "$work/out" 2> "$work/err" || rc=$?
  if [ "$rc" -ge 1 ] && [ "$rc" -lt 128 ] && grep -Eqi -e "$pattern" "$work/err"; then
    echo "  ok   $name: $(head -c 160 "$work/err" | tr '\n' ' ')"
    pass=$((pass + 1))
  else
    echo "  FAIL $name: exit $rc, stderr: $(head -c 300 "$work/err")"
    fail=$((fail + 1))
  fi
}
sim() { "$bin/urbantoll" sim "$@"; }
expect_error "no --nav" "--nav" sim --scene canyon:20,30,300 --duration 10 --out "$work/o"
expect_error "no --duration" "--duration" sim --scene canyon:20,30,300 --nav "$nav" --out "$work/o"
expect_error "no map" "exactly one of --city" sim --nav "$nav" --duration 10 --out "$work/o"
expect_error "city and scene" "exactly one of --city" sim --city "$nav" --scene canyon:20,30,300 --nav "$nav" --duration 10 --out "$work/o"
expect_error "unknown scene" "scene" sim --scene atlantis --nav "$nav" --duration 10 --out "$work/o"
expect_error "rate 20 Hz" "rate" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --rate 20 --out "$work/o"
expect_error "zero vehicles" "vehicles" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --vehicles 0 --out "$work/o"
expect_error "bad start" "--start must be ISO 8601" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --start 2010-13-01T00:00:00 --out "$work/o"
expect_error "bad origin" "--origin" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --origin 95,2 --out "$work/o"
expect_error "missing nav file" "nofile.10n" sim --scene canyon:20,30,300 --nav "$work/nofile.10n" --duration 10 --out "$work/o"
awk 'NR==12 {sub(/D-0/, "Q-0")} {print}' "$nav" > "$work/bad.10n"
expect_error "malformed nav file" "bad.10n:12:" sim --scene canyon:20,30,300 --nav "$work/bad.10n" --duration 10 --out "$work/o"
expect_error "start outside the nav validity" "no satellite .* above the horizon" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --start 2015-01-01T00:00:00 --out "$work/o"
expect_error "unknown route segment" "unknown segment id" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --route nowhere:0 --out "$work/o"
expect_error "bad systems" "system|letter" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --systems GX --out "$work/o"
expect_error "no satellite of the systems" "no satellite of the systems" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --systems C --out "$work/o"
touch "$work/file"
expect_error "output is a file" "output directory" sim --scene canyon:20,30,300 --nav "$nav" --duration 10 --out "$work/file"
# A station's file used far from the station: the Hong Kong files in Paris warn about missing satellites.
hk=$data/urbannav-hk-tst-2019-drive
"$bin/urbantoll" sim --scene canyon:20,30,300 --nav "$hk/hksc1180.19n" --duration 10 --out "$work/hk" --start 2019-04-28T12:50:00 > /dev/null 2> "$work/err" || true
if grep -q "warning" "$work/err"; then
  echo "  ok   station file far away warns: $(grep -m1 warning "$work/err" | head -c 200)"
  pass=$((pass + 1))
else
  echo "  FAIL station file far away: no warning; stderr: $(head -c 300 "$work/err")"
  fail=$((fail + 1))
fi
echo "sim_bad_args: $pass passed, $fail failed"
[ "$fail" -eq 0 ]
