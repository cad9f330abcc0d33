#!/usr/bin/env bash
# The main job: installs the dependencies, builds reach-server and reach-agent, trains the
# default experiment (SAC, all six joints, sparse reward, HER, threshold curriculum) against
# a local headless reach-server that reach-agent starts and stops itself, evaluates it on
# 500 fixed targets and prints the results table and where the pictures are.
# Usage: scripts/train.sh [build-dir] [reach-agent train options, e.g. --episodes 6000]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
shift || true

"$root/scripts/setup.sh" "$build" reach-server reach-agent

out="$root/runs/default"
"$build/bin/reach-agent" train --config "$root/rl_client/experiments/default.yaml" --out "$out" "$@"
echo "metrics: $out/metrics.csv; checkpoint: $out/checkpoint"
