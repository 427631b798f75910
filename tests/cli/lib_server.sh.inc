# Sourced by the end-to-end scripts: check reporting (ok / bad, which sets fail=1), a free loopback
# port, and a bounded stop of a server process (SIGTERM, then SIGKILL).
fail=0
ok() { echo "  ok   $1"; }
bad() { echo "  FAIL $1"; fail=1; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }

# Stop a server process with SIGTERM and wait for it, bounded.
# stop_bounded PID [SECONDS]: returns the server's exit status, or 124 after SIGKILL when it did not
# exit within SECONDS (default 20) of SIGTERM.
stop_bounded() {
  local pid=$1 limit=${2:-20} waited=0
  kill -TERM "$pid" 2> /dev/null || return 0
  while kill -0 "$pid" 2> /dev/null; do
    if [ "$waited" -ge $((limit * 10)) ]; then
      echo "server $pid did not exit within ${limit} s of SIGTERM: killed" >&2
      kill -KILL "$pid" 2> /dev/null || true
      wait "$pid" 2> /dev/null || true
      return 124
    fi
    sleep 0.1
    waited=$((waited + 1))
  done
  local rc=0
  wait "$pid" 2> /dev/null || rc=$?
  return "$rc"
}
