#!/usr/bin/env bash
# The soak of docs/hardening.md: 64 concurrent clients against one local headless reach-server
# for 10 minutes (loopback), each looping Reset + Execute on its own session; per minute the
# episodes, errors, p50/p99 latency and the server's memory. Passes with 0 errors, the last
# minute's p99 within 2x the first's and the server's memory grown < 20 MB after the first
# minute. It stops by itself; not a ctest.
# Usage: scripts/soak.sh [build-dir] [--clients N] [--minutes M]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  build="$1"
  shift
fi
"$root/scripts/setup.sh" "$build" reach-server reach-soak
exec "$build/bin/reach-soak" --clients 64 --minutes 10 "$@"
