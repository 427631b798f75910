#!/usr/bin/env bash
# Makes everything DDS Security needs for urbantoll in one go (docs/security.md):
#   ca.cert.pem / ca.key.pem       the CA (identity CA and permissions CA); keep ca.key.pem offline
#   governance.p7s                 the domain rules (from governance.xml.in), signed by the CA
#   <id>.cert.pem / <id>.key.pem   a certificate and private key per identity, issued by the CA
#   <id>.permissions.p7s           what <id> may publish and subscribe, signed by the CA
# Identities: `server`, `fleet` (an operator gateway / the test fleet of `urbantoll replay`) and
# one per vehicle id. Keys: ECDSA P-256 (prime256v1), signatures SHA-256; documents signed with
# `openssl smime -sign -text` (S/MIME, as Fast DDS's builtin.Access-Permissions reads them).
#
# Usage: make-certs.sh OUT_DIR [--vehicles ID,ID,...] [--fleet-pattern PATTERN[,PATTERN...]]
#                      [--domain-range MIN-MAX|ID] [--days N] [--org NAME] [--protection ENCRYPT|SIGN]
#   --vehicles       vehicle ids (1-32 of A-Za-z0-9._:-), one certificate each (default: none)
#   --fleet-pattern  partitions (fnmatch patterns) the fleet identity may publish epochs in
#                    (default 'veh-*')
#   --domain-range   DDS domains the governance and permissions cover (default 0-232)
#   --days           validity of certificates and grants from now (default 365)
#   --org            O= of every subject (default urbantoll)
#   --protection     topic data and metadata protection (default ENCRYPT; SIGN = integrity and
#                    authenticity without confidentiality, see docs/security.md for the cost)
# An existing CA in OUT_DIR is reused (ca.cert.pem + ca.key.pem), so vehicles can be added later;
# existing identities are re-issued.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d' | sed 's/^# \{0,1\}//' >&2
  exit 2
}
die() {
  echo "make-certs: $*" >&2
  exit 1
}

[ $# -ge 1 ] || usage
case $1 in -h | --help) usage ;; esac
out=$1
shift
vehicles=""
fleet_pattern="veh-*"
domain_range="0-232"
days=365
org=urbantoll
protection=ENCRYPT
while [ $# -gt 0 ]; do
  case $1 in
    --vehicles) vehicles=${2?--vehicles needs a value}; shift 2 ;;
    --fleet-pattern) fleet_pattern=${2?--fleet-pattern needs a value}; shift 2 ;;
    --domain-range) domain_range=${2?--domain-range needs a value}; shift 2 ;;
    --days) days=${2?--days needs a value}; shift 2 ;;
    --org) org=${2?--org needs a value}; shift 2 ;;
    --protection) protection=${2?--protection needs a value}; shift 2 ;;
    -h | --help) usage ;;
    *) die "unknown option $1 (see --help)" ;;
  esac
done
command -v openssl > /dev/null || die "openssl not found (apt install openssl)"
[[ $days =~ ^[1-9][0-9]*$ ]] || die "--days must be a positive integer, not '$days'"
case $protection in ENCRYPT | SIGN) ;; *) die "--protection must be ENCRYPT or SIGN" ;; esac
[[ $org =~ ^[A-Za-z0-9\ ._-]+$ ]] || die "--org: letters, digits, space, . _ - only"

# Domains: one id or MIN-MAX, 0..232.
if [[ $domain_range =~ ^([0-9]+)-([0-9]+)$ ]]; then
  dmin=${BASH_REMATCH[1]} dmax=${BASH_REMATCH[2]}
elif [[ $domain_range =~ ^[0-9]+$ ]]; then
  dmin=$domain_range dmax=$domain_range
else
  die "--domain-range must be MIN-MAX or one domain id, not '$domain_range'"
fi
[ "$dmin" -le "$dmax" ] && [ "$dmax" -le 232 ] || die "--domain-range must lie in 0..232 with MIN <= MAX"
domains_xml="<id_range><min>$dmin</min><max>$dmax</max></id_range>"

# Vehicle ids as the server accepts them; `server` and `fleet` are taken.
IFS=, read -r -a vehicle_ids <<< "$vehicles"
for v in "${vehicle_ids[@]}"; do
  [[ $v =~ ^[A-Za-z0-9._:-]{1,32}$ ]] || die "'$v' is not a vehicle id (1-32 of A-Za-z0-9._:-)"
  case $v in server | fleet | ca | governance) die "'$v' is reserved for another identity or file" ;; esac
done
IFS=, read -r -a fleet_patterns <<< "$fleet_pattern"
[ ${#fleet_patterns[@]} -gt 0 ] || die "--fleet-pattern is empty"
fleet_partitions=""
for p in "${fleet_patterns[@]}"; do
  pattern_re='^[][A-Za-z0-9._:*?-]{1,64}$'
  [[ $p =~ $pattern_re ]] || die "'$p' is not a partition pattern (vehicle-id characters and * ? [ ])"
  fleet_partitions+="<partition>$p</partition>"
done

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
for t in governance.xml.in permissions-server.xml.in permissions-vehicle.xml.in permissions-fleet.xml.in; do
  [ -r "$here/$t" ] || die "template $here/$t missing"
done
mkdir -p "$out"
out=$(cd "$out" && pwd)
umask 077  # private keys readable by their owner only
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Grants: the permissions parser reads local time (mktime); starting a day early keeps a grant
# valid right away in any time zone. Certificates use UTC and start now.
not_before=$(date -u -d '-1 day' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -u -d "+$days days" +%Y-%m-%dT%H:%M:%S)

sign() {  # sign XML P7S: S/MIME clear-signed by the CA
  openssl smime -sign -in "$1" -text -out "$2" -signer "$out/ca.cert.pem" -inkey "$out/ca.key.pem" -md sha256 \
    2> "$tmp/err" || die "signing $2 failed: $(cat "$tmp/err")"
}

if [ -s "$out/ca.cert.pem" ] && [ -s "$out/ca.key.pem" ]; then
  echo "make-certs: reusing the CA in $out"
else
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$out/ca.key.pem" 2> "$tmp/err" ||
    die "CA key: $(cat "$tmp/err")"
  openssl req -x509 -new -key "$out/ca.key.pem" -sha256 -days "$days" -subj "/O=$org/CN=$org CA" \
    -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign,digitalSignature" \
    -out "$out/ca.cert.pem" 2> "$tmp/err" || die "CA certificate: $(cat "$tmp/err")"
  echo "make-certs: CA $(openssl x509 -in "$out/ca.cert.pem" -noout -subject -nameopt RFC2253)"
fi

subst() {  # subst TEMPLATE OUT [KEY VALUE]...: replaces @KEY@ by VALUE
  local template=$1 dst=$2
  shift 2
  local text
  text=$(< "$template")
  while [ $# -gt 0 ]; do
    text=${text//@$1@/$2}
    shift 2
  done
  printf '%s\n' "$text" > "$dst"
}

subst "$here/governance.xml.in" "$tmp/governance.xml" DOMAINS "$domains_xml" \
  METADATA_PROTECTION "$protection" DATA_PROTECTION "$protection"
sign "$tmp/governance.xml" "$out/governance.p7s"

cat > "$tmp/leaf.ext" << 'EOF'
basicConstraints=critical,CA:FALSE
keyUsage=critical,digitalSignature,keyAgreement
EOF
issue() {  # issue IDENTITY ROLE TEMPLATE [KEY VALUE]...: key, certificate, signed permissions
  local id=$1 role=$2 template=$3
  shift 3
  openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:prime256v1 -out "$out/$id.key.pem" 2> "$tmp/err" ||
    die "$id key: $(cat "$tmp/err")"
  openssl req -new -key "$out/$id.key.pem" -sha256 -subj "/O=$org/OU=$role/CN=$id" -out "$tmp/$id.csr" \
    2> "$tmp/err" || die "$id request: $(cat "$tmp/err")"
  openssl x509 -req -in "$tmp/$id.csr" -CA "$out/ca.cert.pem" -CAkey "$out/ca.key.pem" -set_serial "0x$(openssl rand -hex 12)" \
    -days "$days" -sha256 -extfile "$tmp/leaf.ext" -out "$out/$id.cert.pem" 2> "$tmp/err" ||
    die "$id certificate: $(cat "$tmp/err")"
  # The grant's subject is the certificate's, as Fast DDS prints it (RFC 2253).
  local subject
  subject=$(openssl x509 -in "$out/$id.cert.pem" -noout -subject -nameopt RFC2253)
  subject=${subject#subject=}
  subst "$template" "$tmp/$id.permissions.xml" SUBJECT "$subject" NOT_BEFORE "$not_before" \
    NOT_AFTER "$not_after" DOMAINS "$domains_xml" "$@"
  sign "$tmp/$id.permissions.xml" "$out/$id.permissions.p7s"
  chmod 644 "$out/$id.cert.pem" "$out/$id.permissions.p7s"
  echo "make-certs: $id ($subject)"
}

issue server server "$here/permissions-server.xml.in"
issue fleet fleet "$here/permissions-fleet.xml.in" FLEET_PARTITIONS "$fleet_partitions"
for v in "${vehicle_ids[@]}"; do
  issue "$v" vehicle "$here/permissions-vehicle.xml.in" VEHICLE "$v"
done
chmod 644 "$out/ca.cert.pem" "$out/governance.p7s"
echo "make-certs: ${#vehicle_ids[@]} vehicle(s), domains $dmin-$dmax, valid until $not_after UTC, in $out"
echo "make-certs: keep $out/ca.key.pem off the servers and vehicles; each host needs ca.cert.pem, governance.p7s and its own <id>.* files"
