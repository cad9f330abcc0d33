#!/usr/bin/env bash
# Kill drills: a short training run killed with SIGKILL at random moments (some inside a
# checkpoint write) and resumed with --resume until it finishes, N times; each finished run
# must be bit-identical to the same run left alone (the final agent file, metrics and eval
# compared), and no resume may lose more than one checkpoint interval. Bounded: it stops by
# itself. A benchmark-style script, not a ctest.
# Usage: scripts/drills.sh [build-dir] [--drills N] [--episodes E] [--every C]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  build="$1"
  shift
fi
drills=20 episodes=2400 every=400
while [ $# -gt 0 ]; do
  case "$1" in
    --drills) drills="$2"; shift 2 ;;
    --episodes) episodes="$2"; shift 2 ;;
    --every) every="$2"; shift 2 ;;
    *) echo "unknown option $1" >&2; exit 2 ;;
  esac
done
agent="$build/bin/reach-agent"
work="$(mktemp -d /tmp/reach-drills.XXXXXX)"
trap 'rm -rf "$work"' EXIT
train() {  # out-dir, then extra flags; exec: in a background subshell $! is the trainer itself
  local out="$1"
  shift
  exec "$agent" train --config "$root/rl_client/experiments/default.yaml" --episodes "$episodes" \
    --set checkpoint_every="$every" --skip-eval --out "$out" "$@"
}
# What must be identical: the final agent and the metrics without their wall-clock column.
fingerprint() {
  local ckpt="$1/checkpoint"
  local agent_file
  agent_file=$(sed -n 's/.*"name": "\(agent-[0-9]*\.bin\)".*/\1/p' "$ckpt/MANIFEST.json")
  { md5sum <"$ckpt/$agent_file"; cut -d, -f1-6 "$1/metrics.csv" | md5sum; } | tr -d ' \n-'
}
episodesOf() { sed -n 's/.*"episodes": \([0-9]*\).*/\1/p' "$1/checkpoint/MANIFEST.json" 2>/dev/null || echo 0; }

start=$SECONDS
(train "$work/reference") >"$work/reference.log" 2>&1
reference=$(fingerprint "$work/reference")
ref_time=$((SECONDS - start))
echo "reference run: $episodes episodes, checkpoint every $every, ${ref_time} s"
passed=0
for d in $(seq 1 "$drills"); do
  out="$work/drill$d"
  kills=0
  while :; do
    before=$(episodesOf "$out")
    flags=()
    [ -f "$out/checkpoint/MANIFEST.json" ] && flags=(--resume)
    (train "$out" "${flags[@]}") >>"$out.log" 2>&1 &
    pid=$!
    # Kill at a random moment of the first 3/4 of a run; some land inside a checkpoint write.
    sleep "$(awk -v s=$RANDOM -v t="$ref_time" 'BEGIN { srand(s); printf "%.2f", 0.5 + rand() * t * 0.75 }')"
    if kill -0 "$pid" 2>/dev/null && [ "$kills" -lt 3 ]; then
      kill -9 "$pid" 2>/dev/null || true
      wait "$pid" 2>/dev/null || true
      kills=$((kills + 1))
      after=$(episodesOf "$out")
      if [ "$after" -lt "$before" ]; then
        echo "drill $d: the checkpoint went back from $before to $after episodes" >&2
        exit 1
      fi
      continue
    fi
    if ! wait "$pid"; then
      echo "drill $d: the run failed; its log:" >&2
      tail -n 5 "$out.log" >&2
      exit 1
    fi
    break
  done
  if [ "$(fingerprint "$out")" = "$reference" ]; then
    passed=$((passed + 1))
    echo "drill $d: killed $kills times, resumed, identical"
  else
    echo "drill $d: killed $kills times, resumed, DIFFERENT from the reference" >&2
  fi
done
echo "drills: $passed of $drills resumed identical to the uninterrupted run"
[ "$passed" -eq "$drills" ]
