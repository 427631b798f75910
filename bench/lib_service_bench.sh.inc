# Sourced by the service benchmarks (e2e_throughput.sh, server_memory.sh), after `here` and
# `domain` are set: the Hong Kong drive they replay, the domain check, a work directory, and a
# cleanup that stops a running server (bounded, tests/cli/lib_server.sh.inc) and removes it all.
data=$here/tests/data/urbannav-hk-tst-2019-drive
obs=$data/COM3_190428_124409.obs
nav=$data/hksc1180.19n,$data/hksc1180.19b

if ((domain < 90 || domain > 99)); then
  echo "DOMAIN must be 90-99" >&2
  exit 2
fi
source "$here/tests/cli/lib_server.sh.inc"
work=$(mktemp -d)
server_pid=""
cleanup() {
  if [[ -n $server_pid ]]; then stop_bounded "$server_pid" 15 || true; fi
  fastdds shm clean >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT INT TERM
