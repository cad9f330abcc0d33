#!/usr/bin/env bash
# The browser front end: installs the dependencies (Debian packages, the page's npm packages
# from web/package-lock.json), builds reach-server, reach-agent and reach-web, starts a local
# headless reach-server and reach-web on loopback over runs/, and prints the address to open.
# Ctrl-C stops both (trainers started from the page checkpoint first).
# Usage: scripts/web.sh [build-dir] [reach-web options, e.g. --listen 127.0.0.1:8090]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
shift || true

"$root/scripts/setup.sh" "$build" reach-server reach-agent reach-web
"$root/scripts/setup-web.sh"

"$build/bin/reach-server" --listen 127.0.0.1:50051 --log-level warn &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
mkdir -p "$root/runs"
"$build/bin/reach-web" --runs "$root/runs" --server 127.0.0.1:50051 --source-root "$root" "$@"
