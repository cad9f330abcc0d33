#!/usr/bin/env bash
# The page in a real browser: a reach-server, a short finished run, reach-web over them, then
# web/tests/browser_test.mjs drives headless Chromium through it (puppeteer-core) and saves
# screenshots under OUT. Exit 77 (skipped) without Chromium or web/node_modules, unless
# REACH_REQUIRE_BROWSER=1 (CI), where that is a failure.
# Usage: browser_test.sh BIN_DIR SOURCE_ROOT OUT
set -euo pipefail
bin="$1"
root="$2"
out="$3"
chromium="${REACH_CHROMIUM:-/usr/bin/chromium}"
missing=""
[ -x "$chromium" ] || missing="Chromium ($chromium; scripts/install-deps.sh --browser)"
[ -d "$root/web/node_modules/puppeteer-core" ] || missing="$missing web/node_modules (npm ci in web/)"
if [ -n "$missing" ]; then
  echo "browser_test: missing $missing"
  [ "${REACH_REQUIRE_BROWSER:-0}" = 1 ] && exit 1
  exit 77
fi

work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

# Starts "$@" in the background (its pid kept for the cleanup) with its output in
# $work/$name.log, waits for a line matching $pattern and sets $address to the first match.
# Not called in a command substitution: its subshell would lose the pid.
address=""
start() {
  local name="$1" pattern="$2"
  shift 2
  "$@" >"$work/$name.log" 2>&1 &
  pids+=($!)
  for _ in $(seq 600); do
    if grep -qE "$pattern" "$work/$name.log"; then
      address="$(grep -oE "$pattern" "$work/$name.log" | head -1)"
      return 0
    fi
    sleep 0.1
  done
  echo "browser_test: $name did not start:" >&2
  cat "$work/$name.log" >&2
  exit 1
}

start server '127\.0\.0\.1:[0-9]+' "$bin/reach-server" --listen 127.0.0.1:0 --threads 2
server="$address"
mkdir -p "$work/runs"
"$bin/reach-agent" train --config "$root/rl_client/experiments/default.yaml" \
  --out "$work/runs/finished" --server "$server" --episodes 600 \
  --set evaluation.episodes=100 >"$work/train.log" 2>&1 || { cat "$work/train.log"; exit 1; }
start web 'http://127\.0\.0\.1:[0-9]+' "$bin/reach-web" --listen 127.0.0.1:0 \
  --runs "$work/runs" --server "$server" --source-root "$root"
url="$address"
mkdir -p "$out"
node "$root/web/tests/browser_test.mjs" --url "$url" --finished-run finished --out "$out" \
  --config default --episodes 20000
