#!/usr/bin/env bash
# Does watching slow training down? Trains the default experiment against one local
# reach-server, alternately with no viewer and with VIEWERS live-update connections of
# reach-web on the run (curl on /api/runs/<run>/events), ROUNDS times each. The trainer
# checkpoints every CHECKPOINT_EVERY episodes, so that the run has a checkpoint (4.5 MB) for
# most of the time measured: the status of a run with one is what each viewer is sent at every
# report. During both runs a probe asks GET /api/runs every 100 ms, as the page does.
# Prints per round the training speed (episodes / training time from status.json) alone and
# watched, the probe's latency (p50/p95) and how many of its answers showed the checkpoint,
# and the CPU time reach-web spent, then the means and the load of the machine (uptime) before
# and after.
# Usage: scripts/bench-web-viewers.sh [build-dir] [episodes=6000] [viewers=20] [rounds=2]
#                                     [checkpoint_every=500]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
episodes="${2:-6000}"
viewers="${3:-20}"
rounds="${4:-2}"
checkpoint_every="${5:-500}"
bin="$build/bin"
work="$(mktemp -d)"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

echo "load before: $(uptime)"
"$bin/reach-server" --listen 127.0.0.1:50061 --threads 1 --log-level warn &
pids+=($!)
mkdir -p "$work/runs"
"$bin/reach-web" --listen 127.0.0.1:8091 --runs "$work/runs" --server 127.0.0.1:50061 \
  --source-root "$root" >"$work/web.log" 2>&1 &
web_pid=$!
pids+=($web_pid)
sleep 2
web_cpu() { awk -v hz="$(getconf CLK_TCK)" '{print ($14 + $15) / hz}' "/proc/$web_pid/stat"; }

# GET /api/runs every 100 ms until $work/stop-probe exists: one line per answer, the seconds
# it took and whether the run in training showed its checkpoint.
probe() {  # run out
  python3 - "$1" "$2" "$work/stop-probe" <<'EOF'
import json, os, sys, time, urllib.request
run, out, stop = sys.argv[1:4]
with open(out, "w") as f:
    while not os.path.exists(stop):
        t0 = time.perf_counter()
        body = urllib.request.urlopen("http://127.0.0.1:8091/api/runs", timeout=30).read()
        dt = time.perf_counter() - t0
        mine = [r for r in json.loads(body)["runs"] if r["name"] == run]
        ckpt = bool(mine) and mine[0]["checkpoint_episodes"] is not None
        f.write(f"{dt:.6f} {int(ckpt)}\n")
        time.sleep(0.1)
EOF
}

train() {  # name watchers -> prints "episodes/s p50_ms p95_ms probes with_checkpoint web_cpu_s"
  local name="$1" watchers="$2" curls=() probe_pid cpu0
  mkdir -p "$work/runs/$name"
  cpu0="$(web_cpu)"
  for _ in $(seq "$watchers"); do
    curl -sN "http://127.0.0.1:8091/api/runs/$name/events" >/dev/null 2>&1 &
    curls+=($!)
  done
  rm -f "$work/stop-probe"
  probe "$name" "$work/$name.probe" &
  probe_pid=$!
  "$bin/reach-agent" train --config "$root/rl_client/experiments/default.yaml" \
    --out "$work/runs/$name" --server 127.0.0.1:50061 --episodes "$episodes" --skip-eval \
    --set "checkpoint_every=$checkpoint_every" >"$work/$name.log" 2>&1
  touch "$work/stop-probe"
  wait "$probe_pid"
  for c in "${curls[@]}"; do kill "$c" 2>/dev/null || true; done
  python3 - "$work/runs/$name/status.json" "$work/$name.probe" "$cpu0" "$(web_cpu)" <<'EOF'
import json, statistics, sys
s = json.load(open(sys.argv[1]))
rows = [l.split() for l in open(sys.argv[2]) if l.strip()]
ms = sorted(float(r[0]) * 1000 for r in rows)
pct = lambda q: ms[min(len(ms) - 1, int(q * len(ms)))]
print(f"{s['episodes'] / s['wall_time_s']:.2f} {pct(0.5):.1f} {pct(0.95):.1f} {len(ms)} "
      f"{sum(int(r[1]) for r in rows)} {float(sys.argv[4]) - float(sys.argv[3]):.2f}")
EOF
}

results=()
for r in $(seq "$rounds"); do
  read -r a_eps a_p50 a_p95 a_n a_ck a_cpu <<<"$(train "alone$r" 0)"
  read -r w_eps w_p50 w_p95 w_n w_ck w_cpu <<<"$(train "watched$r" "$viewers")"
  echo "round $r: alone $a_eps episodes/s (GET /api/runs p50 $a_p50 ms, p95 $a_p95 ms;" \
    "checkpoint in $a_ck of $a_n answers; reach-web CPU $a_cpu s); $viewers viewers" \
    "$w_eps episodes/s (GET /api/runs p50 $w_p50 ms, p95 $w_p95 ms; checkpoint in $w_ck of" \
    "$w_n answers; reach-web CPU $w_cpu s)"
  results+=("$a_eps $w_eps $w_p50 $w_p95")
done
python3 - "$viewers" "${results[@]}" <<'EOF'
import statistics, sys
viewers = sys.argv[1]
rows = [list(map(float, r.split())) for r in sys.argv[2:]]
a = statistics.mean(r[0] for r in rows)
w = statistics.mean(r[1] for r in rows)
# Other work on the machine moves both numbers from run to run: the median of the rounds'
# ratios says more than the ratio of the means.
ratio = statistics.median(r[1] / r[0] for r in rows)
print(f"mean: {a:.2f} episodes/s alone, {w:.2f} watched by {viewers} ({100 * (w / a - 1):+.1f} %); "
      f"median of the rounds' ratios {100 * (ratio - 1):+.1f} %; "
      f"GET /api/runs while watched: p50 {statistics.mean(r[2] for r in rows):.1f} ms, "
      f"p95 {max(r[3] for r in rows):.1f} ms (worst round)")
EOF
echo "load after: $(uptime)"
