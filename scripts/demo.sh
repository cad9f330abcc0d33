#!/usr/bin/env bash
# Builds reach-server and reach-demo, starts the server on a free loopback port, runs the
# demo client against it and stops the server again.
# Usage: scripts/demo.sh [build-dir] [reach-demo options...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
shift || true

"$root/scripts/setup.sh" "$build" reach-server reach-demo

fifo="$(mktemp -u)"
mkfifo "$fifo"
server_pid=""
cleanup() {
  if [[ -n "$server_pid" ]] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"
    wait "$server_pid" || true
  fi
  rm -f "$fifo"
}
trap cleanup EXIT INT TERM

"$build/bin/reach-server" --listen 127.0.0.1:0 >"$fifo" &
server_pid=$!
# The server prints exactly one line on stdout once it accepts calls.
read -r -t 60 line <"$fifo" || { echo "reach-server did not start" >&2; exit 1; }
address="${line##* }"
echo "$line"
"$build/bin/reach-demo" --server "$address" "$@"
