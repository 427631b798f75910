#!/usr/bin/env bash
# Runs store_bench against SQLite and a throw-away PostgreSQL server (initdb in a temp dir, a free
# port, stopped and removed at exit). The server runs with its default durability (fsync on), as
# a deployment would. Usage: bench/store_bench.sh [build/bin] [store_bench args...]
set -euo pipefail
bin=${1:-build/bin}
shift || true
pgbin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)
[ -x "$pgbin/initdb" ] || { echo "store_bench.sh: no PostgreSQL server binaries in /usr/lib/postgresql" >&2; exit 1; }
dir=$(mktemp -d /tmp/urbantoll_pgbench_XXXXXX)
as=()
if [ "$(id -u)" -eq 0 ]; then  # initdb refuses root: the cluster belongs to the postgres user
  chown postgres "$dir"
  as=(runuser -u postgres --)
fi
port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
cleanup() {
  "${as[@]}" "$pgbin/pg_ctl" -D "$dir/data" -m fast -w stop >/dev/null 2>&1 || true
  rm -rf "$dir"
}
trap cleanup EXIT
"${as[@]}" "$pgbin/initdb" -D "$dir/data" -A trust -U postgres >"$dir/initdb.log" 2>&1
"${as[@]}" "$pgbin/pg_ctl" -D "$dir/data" -l "$dir/log" -w \
  -o "-p $port -k $dir -c listen_addresses=127.0.0.1" start >/dev/null
"$bin/store_bench" --pg "postgresql://postgres@127.0.0.1:$port/postgres" "$@"
