#!/usr/bin/env bash
# Reproduces the paper's results table: trains every experiment of rl_client/experiments/
# (one per row of the paper, the custom TD3 and the three DDPG thresholds, plus default.yaml)
# for each seed into runs/reproduce/<name>/seed<N>/, each against a local headless
# reach-server that reach-agent starts itself, then writes the table with
# `reach-agent report` (ours mean ± std over the seeds beside the paper's numbers).
#
# A benchmark, not a CI test. Cost: the 20 experiments train 258,000 episodes per seed
# (TD3 A1 4 x 10,000, A2 30,000, A3 60,000, custom TD3 25,000, SAC A1 4 x 5,000, A2 17,000,
# A3 18,000, default 18,000, DDPG 3 x 10,000), all at 5 updates per episode, and a
# 500-episode evaluation per run. Measured on the 2-core dev machine (2026-12-21, idle,
# --jobs 2 --only '^(ddpg|default|sac_a|td3)'): 17.3 min for the paper's table with 3 seeds
# (default 54 s, TD3 A3 2.5 min per run, two runs at a time); the table is in
# docs/reproduction.md.
# Interrupted? Run it again: finished runs (eval/eval.json present) are skipped and a run
# with a checkpoint resumes from it.
#
# Usage: scripts/reproduce.sh [build-dir] [--seeds "1 2 3"] [--only REGEX] [--jobs N]
#   --only REGEX  experiments whose name matches (grep -E), e.g. '^td3_a1_'
#   --jobs N      runs at the same time (default 1); the local servers' threads are split
#                 between them
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  build="$1"
  shift
fi
seeds="1 2 3"
only="."
jobs=1
while [ $# -gt 0 ]; do
  case "$1" in
    --seeds) seeds="$2"; shift 2 ;;
    --only) only="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    *) echo "reproduce: unknown option $1" >&2; exit 2 ;;
  esac
done
case "$jobs" in '' | *[!0-9]* | 0) echo "reproduce: --jobs needs a positive number" >&2; exit 2 ;; esac

"$root/scripts/setup.sh" "$build" reach-server reach-agent
agent="$build/bin/reach-agent"
runs="$root/runs/reproduce"
mkdir -p "$runs"
# One job: reach-agent's default (a local server on all cores but one, the learner on the
# last, its twin critics on a second thread while the server is idle). Several: the cores are
# split between the jobs' servers, and each learner keeps to one thread (the jobs fill the
# cores already). The runs are the same either way.
threads_arg=()
if [ "$jobs" -gt 1 ]; then
  threads=$(($(nproc) / jobs))
  [ "$threads" -ge 1 ] || threads=1
  threads_arg=(--local-threads "$threads" --learner-threads 1)
fi

run_one() {  # name seed
  local name="$1" seed="$2"
  local out="$runs/$name/seed$seed"
  local resume=()
  [ -f "$out/checkpoint/MANIFEST.json" ] && resume=(--resume)
  mkdir -p "$out"
  local t0=$SECONDS
  if "$agent" train --config "$root/rl_client/experiments/$name.yaml" --out "$out" \
    --seed "$seed" "${threads_arg[@]}" "${resume[@]}" >"$out/train.log" 2>&1; then
    echo "reproduce: $name seed $seed done in $((SECONDS - t0)) s"
  else
    echo "reproduce: $name seed $seed FAILED (see $out/train.log)" >&2
  fi
}

todo=0
t_start=$SECONDS
for config in "$root"/rl_client/experiments/*.yaml; do
  name="$(basename "$config" .yaml)"
  echo "$name" | grep -Eq -- "$only" || continue
  for seed in $seeds; do
    if [ -f "$runs/$name/seed$seed/eval/eval.json" ]; then
      echo "reproduce: $name seed $seed already evaluated, skipped"
      continue
    fi
    todo=$((todo + 1))
    echo "reproduce: $name seed $seed ..."
    run_one "$name" "$seed" &
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
  done
done
wait
echo "reproduce: $todo runs in $((SECONDS - t_start)) s"

"$agent" report --runs "$runs" --out "$runs/report.md"
echo "table: $runs/report.md"
