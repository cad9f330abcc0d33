#!/usr/bin/env bash
# Does watching slow training down? Trains the default experiment against one local
# reach-server, alternately with no viewer and with VIEWERS live-update connections of
# reach-web on the run (curl on /api/runs/<run>/events), ROUNDS times each, and prints each
# run's training time from its status.json and the mean slowdown.
# Usage: scripts/bench-web-viewers.sh [build-dir] [episodes=6000] [viewers=20] [rounds=2]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
episodes="${2:-6000}"
viewers="${3:-20}"
rounds="${4:-2}"
bin="$build/bin"
work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

"$bin/reach-server" --listen 127.0.0.1:50061 --threads 1 --log-level warn &
pids+=($!)
mkdir -p "$work/runs"
"$bin/reach-web" --listen 127.0.0.1:8091 --runs "$work/runs" --server 127.0.0.1:50061 \
  --source-root "$root" >"$work/web.log" 2>&1 &
pids+=($!)
sleep 2

train() {  # name watchers -> prints the training time
  local name="$1" watchers="$2" curls=()
  mkdir -p "$work/runs/$name"
  for _ in $(seq "$watchers"); do
    curl -sN "http://127.0.0.1:8091/api/runs/$name/events" >/dev/null 2>&1 &
    curls+=($!)
  done
  "$bin/reach-agent" train --config "$root/rl_client/experiments/default.yaml" \
    --out "$work/runs/$name" --server 127.0.0.1:50061 --episodes "$episodes" --skip-eval \
    >"$work/$name.log" 2>&1
  for c in "${curls[@]}"; do kill "$c" 2>/dev/null || true; done
  python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_time_s'])" \
    "$work/runs/$name/status.json"
}

alone=0
watched=0
for r in $(seq "$rounds"); do
  a="$(train "alone$r" 0)"
  w="$(train "watched$r" "$viewers")"
  echo "round $r: $a s alone, $w s with $viewers viewers"
  alone="$(python3 -c "print($alone + $a)")"
  watched="$(python3 -c "print($watched + $w)")"
done
python3 -c "a=$alone/$rounds; w=$watched/$rounds; print(f'mean: {a:.2f} s alone, {w:.2f} s watched by $viewers: {100*(w/a-1):+.1f} %')"
