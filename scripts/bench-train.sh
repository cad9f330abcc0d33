#!/usr/bin/env bash
# Training throughput end to end (a benchmark, not a test): reach-agent trains the default
# experiment against a local headless reach-server it starts itself, physics and gRPC
# included, and this prints episodes per second for
#   collect   - the environment alone: random actions, no updates (learning_starts > episodes;
#               the curriculum's noise-free evaluations, ~8 % more episodes, still run)
#   default   - the README's main job as configured (SAC, 5 updates per episode, overlapped,
#               the twin critics on a second thread while the server is idle)
#   1-thread  - the same with the learner on one thread (--learner-threads 1)
#   256-bit   - the same with the kernels on 256-bit registers (REACH_SIMD=avx2; the same run
#               where the CPU has AVX-512)
#   serial    - the same with collection and training one after the other (no overlap)
#   no-rexp   - default without refined exploration (its cost: refined actions on the learner)
# Usage: scripts/bench-train.sh [build-dir] [--episodes N]   (default 18000)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  build="$1"
  shift
fi
episodes=18000
if [ "${1:-}" = "--episodes" ]; then episodes="$2"; fi
"$root/scripts/setup.sh" "$build" reach-server reach-agent >/dev/null

out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
run() {  # label, then --set overrides
  local label="$1"
  shift
  local line
  line="$("$build/bin/reach-agent" train --config "$root/rl_client/experiments/default.yaml" \
    --out "$out/$label" --episodes "$episodes" --skip-eval "$@" 2>&1 | grep 'reach-agent: finished')"
  local done secs updates
  done="$(echo "$line" | sed -E 's/.* after ([0-9]+) episodes.*/\1/')"
  updates="$(echo "$line" | sed -E 's/.* ([0-9]+) updates in .*/\1/')"
  secs="$(echo "$line" | sed -E 's/.* updates in ([0-9.]+) s .*/\1/')"
  printf '%-8s %6d episodes %7d updates %6.1f s  %5.0f episodes/s\n' "$label" "$done" \
    "$updates" "$secs" "$(awk -v e="$done" -v s="$secs" 'BEGIN{print e/s}')"
}
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
run collect --set hyperparameters.learning_starts=$((episodes + 1000))
run default
run 1-thread --learner-threads 1
REACH_SIMD=avx2 run 256-bit
run serial --set hyperparameters.overlap_collection=false
run no-rexp --set hyperparameters.refine_explore_fraction=0
