#!/usr/bin/env bash
# urbantoll audit http and the audit CLI's other commands on the known trip (lib_audit.sh.inc):
# the API on a free loopback port answers each endpoint with JSON (charges with filters, explain,
# chain verdicts, integrity, vehicles, the trip report), 400 with a JSON error for bad parameters,
# 405 for other methods, 404 for unknown paths; explain / totals / integrity on the command line.
# Usage: audit_http.sh BIN_DIR DATA_DIR
set -euo pipefail
bin=$1
work=$(mktemp -d)
pid=
cleanup() { [ -n "$pid" ] && kill "$pid" 2> /dev/null; wait 2> /dev/null; rm -rf "$work"; }
trap cleanup EXIT
fail() { echo "audit_http: FAIL: $*" >&2; [ -f "$work/http.log" ] && cat "$work/http.log" >&2; exit 1; }
# shellcheck source=lib_audit.sh.inc
source "$(dirname "$0")/lib_audit.sh.inc"
make_audit_db "$work/audit.db" "$work/street.osm" "$work/zones.geojson"

"$bin/urbantoll" audit http --db "$work/audit.db" --port 0 --roads "$work/street.osm" --zones "$work/zones.geojson" \
  2> "$work/http.log" &
pid=$!
port=
for _ in $(seq 1 100); do
  port=$(sed -n 's#.*on http://127.0.0.1:\([0-9]*\)/v1/.*#\1#p' "$work/http.log")
  [ -n "$port" ] && break
  kill -0 "$pid" 2> /dev/null || fail "audit http exited"
  sleep 0.1
done
[ -n "$port" ] || fail "no port announced"
base=http://127.0.0.1:$port

# status BODY_FILE METHOD PATH: prints the HTTP status.
status() { curl -s -o "$1" -w '%{http_code}' -X "$2" "$base$3"; }
check() {  # check EXPECTED_STATUS METHOD PATH PYTHON_ASSERTION_ON_j
  local got
  got=$(status "$work/body" "$2" "$3")
  [ "$got" = "$1" ] || fail "$2 $3: status $got, expected $1: $(head -c 300 "$work/body")"
  python3 -c "import json,sys; j=json.load(open(sys.argv[1])); assert $4, j" "$work/body" ||
    fail "$2 $3: $(head -c 300 "$work/body")"
  echo "  $2 $3 -> $got"
}
check 200 GET "/v1/charges" "j['count'] == 3 and not j['truncated']"
check 200 GET "/v1/charges?vehicle=car-1&zone=ccz&day=2026-03-02&trip=2026-03-02T08:15:00Z" \
  "[c['evidence'] for c in j['charges']] == ['good', 'degraded']"
check 200 GET "/v1/charges?day=2026-03-03" "j['count'] == 0"
check 200 GET "/v1/charges/explain?vehicle=car-1&trip=2026-03-02T08:15:00Z" \
  "len(j['fixes']) == 25 and j['charges'][1]['detail']['evidence'] == {'protection_level': 3} and j['chain']['intact']"
check 200 GET "/v1/chains/verify" "j['intact'] and len(j['chains']) == 2"
check 200 GET "/v1/chains/verify?vehicle=car-1" "j['chains'][0]['records'] == 2"
check 200 GET "/v1/integrity" \
  "[g for g in j['groups'] if g['zone'] == 'ccz'][0]['by_evidence']['degraded']['amount_share'] == 50 / 220"
check 200 GET "/v1/vehicles" "j['vehicles'] == ['<script>alert(1)</script>', 'car-1']"
check 400 GET "/v1/charges?day=2026-02-30" "j['error'] == 'day: 2026-02-30 is not a calendar date'"
check 400 GET "/v1/charges?speed=1" "j['error'] == \"unknown parameter 'speed'\""
check 400 GET "/v1/charges/explain?trip=x" "j['error'] == \"parameter 'vehicle' is required\""
check 404 GET "/v1/charges/explain?vehicle=car-1&trip=nope" "j['status'] == 404"
check 404 GET "/v1/nothing" "j['error'] == 'no such endpoint: /v1/nothing'"
for method in POST PUT DELETE PATCH; do
  check 405 "$method" "/v1/charges" "j['error'] == 'read-only API: GET only'"
done
got=$(status "$work/report.html" GET "/v1/trips/car-1/2026-03-02T08:15:00Z/report.html")
[ "$got" = 200 ] || fail "report: status $got"
grep -q 'id="matched-path"' "$work/report.html" && grep -q 'data-zone="ccz"' "$work/report.html" ||
  fail "the served report lacks the path or the zone"
echo "  GET /v1/trips/car-1/.../report.html -> 200 ($(wc -c < "$work/report.html") bytes)"
kill "$pid"
wait "$pid" || true
pid=
grep -q "audit http: stopping (SIGTERM)" "$work/http.log" || fail "no clean stop"

# The other commands.
"$bin/urbantoll" audit explain --db "$work/audit.db" --vehicle car-1 --trip "$audit_trip" > "$work/explain.txt"
grep -q "vehicle car-1, trip 2026-03-02T08:15:00Z: 2 charges, 25 fixes; chain intact" "$work/explain.txt" ||
  fail "explain: $(cat "$work/explain.txt")"
grep -q "evidence protection_level: 3" "$work/explain.txt" || fail "explain evidence: $(cat "$work/explain.txt")"
"$bin/urbantoll" audit explain --db "$work/audit.db" --vehicle car-1 --trip "$audit_trip" --zone ccz --format json |
  python3 -c "import json,sys; j=json.load(sys.stdin); assert len(j['charges']) == 2, j" || fail "explain json"
"$bin/urbantoll" audit totals --db "$work/audit.db" --by zone --format json |
  python3 -c "import json,sys; j=json.load(sys.stdin); assert j == [{'key':'ccz','currency':'GBP','records':3,'distance_m':173.9,'amount_minor':220}], j" ||
  fail "totals"
"$bin/urbantoll" audit integrity --db "$work/audit.db" > "$work/integrity.txt"
grep -Eq "^ccz +GBP +degraded +1 +60.0 +34.5 % +50 +22.7 %" "$work/integrity.txt" || fail "integrity: $(cat "$work/integrity.txt")"
if "$bin/urbantoll" audit charges --db "$work/audit.db" --day 2026-3-1 2> "$work/bad.log"; then fail "a bad day was accepted"; fi
grep -q "day: '2026-3-1' is not YYYY-MM-DD" "$work/bad.log" || fail "bad day: $(cat "$work/bad.log")"
echo "audit_http: OK"
