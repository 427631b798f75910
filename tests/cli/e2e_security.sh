#!/usr/bin/env bash
# DDS Security end to end (docs/security.md): certificates from deploy/security/make-certs.sh,
# `urbantoll serve --security`, and replays / probes with various identities on loopback:
#   - a vehicle publishes its own epochs: stored;
#   - an unauthenticated participant, a certificate of another CA, and a vehicle key with
#     permissions it signed itself are not matched: nothing stored, no fix read;
#   - a vehicle cannot create a writer in another vehicle's partition (nor in "*"), cannot
#     publish a PositionFix, cannot read fixes (local access control refuses the entity);
#   - a vehicle writer in its own partition carrying another vehicle's id is refused by the
#     server (writer_mismatch) -- the server-side rule;
#   - the fleet identity publishes epochs and ephemerides and reads its fixes.
# Usage: e2e_security.sh BIN_DIR DATA_DIR
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/lib_server.sh.inc"
bin=$1
data=$2
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
make_certs=$here/../../deploy/security/make-certs.sh
hk=$data/urbannav-hk-tst-2019-drive
obs=$hk/COM3_190428_124409.obs
nav=$hk/hksc1180.19n,$hk/hksc1180.19b
domain=53
probe=$bin/security_probe
command -v sqlite3 > /dev/null || { echo "e2e_security: sqlite3 not installed" >&2; exit 1; }
command -v openssl > /dev/null || { echo "e2e_security: openssl not installed" >&2; exit 1; }
[ -x "$probe" ] || { echo "e2e_security: $probe not built" >&2; exit 1; }
work=$(mktemp -d)
server_pid=""
probe_pid=""
cleanup() {
  if [ -n "$probe_pid" ]; then kill "$probe_pid" 2> /dev/null || true; wait "$probe_pid" 2> /dev/null || true; fi
  if [ -n "$server_pid" ]; then stop_bounded "$server_pid" || true; fi
  fastdds shm clean > /dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
port=$(free_port)
rows() { sqlite3 "$work/fixes.db" "select count(*) from fixes where vehicle = '$1'" 2> /dev/null || echo 0; }
wait_rows() {  # wait_rows VEHICLE N: up to 5 s for N rows; prints the count
  local n
  for _ in $(seq 50); do
    n=$(rows "$1")
    [ "$n" -ge "$2" ] && break
    sleep 0.1
  done
  echo "$n"
}
metric() {  # metric REASON: the rejection counter's value (0 when not exported yet)
  local v
  v=$(curl -sf "http://127.0.0.1:$port/metrics" | awk -v r="reason=\"$1\"" 'index($0, "urbantoll_epochs_rejected_total{" r "}") == 1 {print $2}')
  echo "${v:-0}"
}
replay() {  # replay LOG ARGS...: a 20-epoch replay of the drive; returns its exit status
  local log=$1
  shift
  timeout 40 "$bin/urbantoll" replay --domain $domain --source "$obs" --limit 20 --match-timeout 3 "$@" \
    > "$log.out" 2> "$log.err"
}
received() { python3 -c 'import json,sys; print(json.loads(sys.argv[1])["fixes_received"])' "$(tail -1 "$1.out")"; }

# Certificates: the real CA with two vehicles and a fleet allowed the flt-* partitions; another CA.
bash "$make_certs" "$work/sec" --vehicles sec-0001,sec-0002 --fleet-pattern 'flt-*' --domain-range $domain --days 2 \
  > "$work/certs.log" 2>&1 || { cat "$work/certs.log"; exit 1; }
bash "$make_certs" "$work/other" --vehicles oca-0001 --org "other CA" > /dev/null 2>&1
n=$(ls "$work/sec"/*.pem "$work/sec"/*.p7s | wc -l)
if [ "$n" -eq 15 ] && openssl smime -verify -in "$work/sec/sec-0001.permissions.p7s" -CAfile "$work/sec/ca.cert.pem" \
  -text > /dev/null 2>&1; then ok "make-certs.sh: CA, server, fleet, 2 vehicles, signed governance and permissions"
else bad "make-certs.sh: $n files: $(ls "$work/sec")"; fi

# A missing file is named.
mkdir "$work/empty"
if "$bin/urbantoll" serve --domain $domain --db "$work/db0" --metrics-port 0 --security "$work/empty" \
  > /dev/null 2> "$work/missing.err"; then bad "serve started without security files"
elif grep -q "missing file $work/empty/ca.cert.pem" "$work/missing.err"; then ok "missing file named: $(grep -o 'missing file [^ ]*' "$work/missing.err")"
else bad "missing file: $(tail -2 "$work/missing.err")"; fi

"$bin/urbantoll" serve --domain $domain --db "$work/fixes.db" --metrics-port "$port" --duration 120 --nav "$nav" \
  --security "$work/sec" > "$work/serve.log" 2>&1 &
server_pid=$!
for _ in $(seq 100); do curl -sf "http://127.0.0.1:$port/metrics" > /dev/null && break; sleep 0.1; done
grep -q "DDS Security on: identity server" "$work/serve.log" && ok "serve: DDS Security on (identity server)" ||
  bad "serve log: $(tail -3 "$work/serve.log")"

# Positive control: vehicle sec-0001 with its own certificate; no fix reader (--wait-fixes 0).
if replay "$work/own" --security "$work/sec" --identity sec-0001 --id-prefix sec --vehicles 1 --wait-fixes 0; then
  n=$(wait_rows sec-0001 20)
  [ "$n" -eq 20 ] && ok "vehicle sec-0001, own certificate: 20 epochs stored" || bad "vehicle sec-0001: $n rows, want 20"
else bad "vehicle sec-0001 replay failed: $(tail -3 "$work/own.err")"; fi

# An unauthenticated participant (no security) does not match the server's reader.
if replay "$work/anon" --id-prefix anon --vehicles 1 --wait-fixes 0; then bad "unauthenticated replay matched the server"
elif grep -q "no GnssEpoch reader matched" "$work/anon.err"; then ok "unauthenticated participant: not matched"
else bad "unauthenticated replay: $(tail -2 "$work/anon.err")"; fi

# A certificate (and governance, permissions) of another CA: authentication fails.
if replay "$work/oca" --security "$work/other" --identity oca-0001 --id-prefix oca --vehicles 1 --wait-fixes 0; then
  bad "another CA's certificate matched the server"
elif grep -q "no GnssEpoch reader matched" "$work/oca.err"; then ok "certificate of another CA: not matched"
else bad "another CA: $(tail -2 "$work/oca.err")"; fi

# A stolen vehicle key with permissions its holder signed (another permissions CA) granting every
# sec-* partition: it joins locally, the server refuses its permissions.
mkdir "$work/forged"
cp "$work/sec/ca.cert.pem" "$work/sec/sec-0001.cert.pem" "$work/sec/sec-0001.key.pem" "$work/forged/"
cp "$work/other/ca.cert.pem" "$work/forged/permissions_ca.cert.pem"
cp "$work/other/governance.p7s" "$work/forged/governance.p7s"
subject=$(openssl x509 -in "$work/sec/sec-0001.cert.pem" -noout -subject -nameopt RFC2253)
sed -e "s|@SUBJECT@|${subject#subject=}|" -e "s|@NOT_BEFORE@|2000-01-01T00:00:00|" -e "s|@NOT_AFTER@|2099-01-01T00:00:00|" \
  -e "s|@DOMAINS@|<id>$domain</id>|" -e "s|@FLEET_PARTITIONS@|<partition>*</partition>|" \
  "$here/../../deploy/security/permissions-fleet.xml.in" > "$work/forged/perm.xml"
openssl smime -sign -in "$work/forged/perm.xml" -text -out "$work/forged/sec-0001.permissions.p7s" \
  -signer "$work/other/ca.cert.pem" -inkey "$work/other/ca.key.pem" 2> /dev/null
if replay "$work/forged" --security "$work/forged" --identity sec-0001 --id-prefix sec --vehicles 2 --wait-fixes 0; then
  bad "self-signed permissions matched the server"
elif grep -q "no GnssEpoch reader matched" "$work/forged.err"; then ok "vehicle key with self-signed permissions: not matched"
else bad "self-signed permissions: $(tail -2 "$work/forged.err")"; fi

# A vehicle may not create a writer in another vehicle's partition, nor in "*".
if replay "$work/other_id" --security "$work/sec" --identity sec-0001 --id-prefix sec --vehicles 2 --wait-fixes 0; then
  bad "sec-0001 created a writer in partition sec-0002"
elif grep -q "GnssEpoch writer in partition(s) sec-0001,sec-0002: refused by access control" "$work/other_id.err"; then
  ok "sec-0001 writing in partition sec-0002: refused locally"
else bad "sec-0001 in sec-0002's partition: $(tail -2 "$work/other_id.err")"; fi
if replay "$work/wild" --security "$work/sec" --identity sec-0001 --id-prefix sec --vehicles 2 --partition '*' --wait-fixes 0; then
  bad "sec-0001 created a writer in partition *"
elif grep -q "refused by access control" "$work/wild.err"; then ok "sec-0001 writing in partition *: refused locally"
else bad "sec-0001 in partition *: $(tail -2 "$work/wild.err")"; fi

# Server-side rule: sec-0001's writer in its own partition carrying sec-0002's epochs.
before=$(metric writer_mismatch)
if replay "$work/mismatch" --security "$work/sec" --identity sec-0001 --id-prefix sec --vehicles 2 --partition sec-0001 \
  --wait-fixes 0; then
  sleep 1
  after=$(metric writer_mismatch)
  if [ "$((after - before))" -eq 20 ]; then ok "sec-0002's epochs from sec-0001's writer: writer_mismatch +20"
  else bad "sec-0002's epochs from sec-0001's writer: writer_mismatch $before -> $after, want +20 (server rule)"; fi
else bad "mismatch replay failed: $(tail -2 "$work/mismatch.err")"; fi

# A vehicle may not publish fixes, nor read them.
if "$probe" --domain $domain --security "$work/sec" --identity sec-0001 --wait 1 write-fix sec-0002 > "$work/wfix.out" 2>&1; then
  bad "sec-0001 created a PositionFix writer: $(tail -1 "$work/wfix.out")"
elif grep -q "write-fix: refused" "$work/wfix.out"; then ok "sec-0001 publishing a PositionFix: refused"
else bad "sec-0001 PositionFix writer: $(tail -2 "$work/wfix.out")"; fi
if replay "$work/read" --security "$work/sec" --identity sec-0002 --id-prefix sec --vehicles 2 --partition sec-0002 \
  --wait-fixes 5; then bad "sec-0002 read fixes"
elif grep -q "PositionFix reader: refused by access control" "$work/read.err"; then ok "sec-0002 reading fixes: refused"
else bad "sec-0002 reading fixes: $(tail -2 "$work/read.err")"; fi

# The fleet identity: ephemerides, epochs of flt-0001, and its fixes back; meanwhile an
# unauthenticated reader of fixes gets nothing.
"$probe" --domain $domain --wait 12 read-fix > "$work/spy.out" 2>&1 &
probe_pid=$!
sleep 0.5
if replay "$work/fleet" --security "$work/sec" --identity fleet --id-prefix flt --vehicles 1 --nav "$nav" --wait-fixes 10; then
  r=$(received "$work/fleet")
  [ "$r" -eq 20 ] && ok "fleet: 20 epochs, 20 fixes received" || bad "fleet: $r fixes received, want 20"
else bad "fleet replay failed: $(tail -3 "$work/fleet.err")"; fi
wait "$probe_pid" || true
probe_pid=""
grep -q "matched 0 writer(s), received 0 fixes" "$work/spy.out" && ok "unauthenticated fix reader: $(tail -1 "$work/spy.out")" ||
  bad "unauthenticated fix reader: $(tail -1 "$work/spy.out")"

# Nothing of the refused participants in the store.
for v in anon-0001 oca-0001 sec-0002; do
  n=$(rows "$v")
  [ "$n" -eq 0 ] && ok "no fix stored for $v" || bad "$n fixes stored for $v"
done
n=$(rows sec-0001)
[ "$n" -eq 20 ] && ok "sec-0001: still 20 rows" || bad "sec-0001: $n rows, want 20"

if ! stop_bounded "$server_pid"; then bad "server exit status"; fi
server_pid=""
[ "$fail" -eq 0 ] || { echo "server log:"; tail -20 "$work/serve.log"; exit 1; }
echo "e2e_security: authentication, access control and encryption enforced"
