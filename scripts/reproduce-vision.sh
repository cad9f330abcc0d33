#!/usr/bin/env bash
# The paper's image half, part 1: the target taken from the top-view camera.
#   1. data sets from a local headless reach-server (reach-vision dataset): 3000-frame test
#      sets (arm at its initial pose; at random poses; cylinders on their side; a physical
#      cylinder the arm may topple) and a training pool, every one with its own seeds;
#   2. the CNN extractor (locator and refiner) trained on 500, 2000 (the paper's size) and 8000
#      frames;
#   3. both extractors on every test set (reach-vision extract), into runs/vision/*.json;
#   4. the agents of the paper's image rows (TD3 joints 1-3 + 5, dense, HER) and the default
#      SAC agent, 3 seeds each (scripts/reproduce.sh trains them if missing), evaluated with
#      the target from each extractor beside the ground truth: runs/vision/image_rows.md.
# A benchmark, not a test: about 25 min on the 2-core dev machine (docs/vision.md). Finished
# steps are skipped when run again.
# Usage: scripts/reproduce-vision.sh [build-dir] [--seeds "1 2 3"]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then
  build="$1"
  shift
fi
seeds="1 2 3"
if [ "${1:-}" = "--seeds" ]; then seeds="$2"; fi

"$root/scripts/setup.sh" "$build" reach-server reach-agent reach-vision
vision="$build/bin/reach-vision"
agent="$build/bin/reach-agent"
out="$root/runs/vision"
mkdir -p "$out"

record() {  # name, then reach-vision dataset options
  local name="$1"
  shift
  [ -f "$out/$name/index.csv" ] && return 0
  "$vision" dataset --out "$out/$name" "$@"
}
# Test sets: frames no model was trained on (other seeds than the training pool's).
record test_initial --frames 3000 --seed 1
record test_random --frames 3000 --arm random --seed 2
record test_on_side --frames 3000 --on-side 1 --seed 3
record test_physical --frames 3000 --arm random --cylinder physical --on-side 0.2 --seed 4
# The training pool: 60 % at the initial pose, 25 % at random poses, 15 % on their side.
record train_initial --frames 4800 --seed 101
record train_random --frames 2000 --arm random --seed 102
record train_on_side --frames 1200 --on-side 1 --seed 103

# The same number of frame passes for each size (80,000 for the locator, three times that for
# the refiner): 160, 40 and 10 epochs.
train() {  # frames, epochs
  local n="$1" epochs="$2"
  local model="$out/cnn_$n.bin"
  [ -f "$model" ] && return 0
  local a=$((n * 60 / 100)) b=$((n * 25 / 100))
  local c=$((n - a - b))
  local t0=$SECONDS
  "$vision" train-cnn --data "$out/train_initial" "$out/train_random" "$out/train_on_side" \
    --limit "$a" "$b" "$c" --epochs "$epochs" --out "$model" >"$out/cnn_$n.log" 2>&1
  echo "train-cnn on $n frames: $((SECONDS - t0)) s; $(grep '^epoch' "$out/cnn_$n.log" | tail -n 1)"
}
train 500 160
train 2000 40
train 8000 10

table="$out/extraction.md"
{
  echo "| test set | extractor | frames | declined | x mean / p95 / max (mm) | y mean / p95 / max (mm) | us/frame |"
  echo "|---|---|---|---|---|---|---|"
  # The row of reach-vision extract's table (the lines after it count the declined frames).
  row() { grep '^| \(classical\|cnn\) |' | tail -n 1; }
  for set in test_initial test_random test_on_side test_physical; do
    "$vision" extract --data "$out/$set" --json "$out/${set}_classical.json" | row |
      sed "s/^| classical/| $set | classical/"
    for n in 500 2000 8000; do
      "$vision" extract --data "$out/$set" --method cnn --model "$out/cnn_$n.bin" \
        --json "$out/${set}_cnn_$n.json" | row | sed "s/^| cnn/| $set | cnn ($n frames)/"
    done
  done
} >"$table"
cat "$table"

# The image rows: each seed's agent with the target from the truth, classical, the CNN.
"$root/scripts/reproduce.sh" "$build" --seeds "$seeds" --only '^(default|td3_a2_dense_her)$'
rows="$out/image_rows.md"
{
  echo "| experiment | seed | target from | avg d (m) | 10cm | 7cm | 5cm | 3cm | 2cm | 1cm | frames declined |"
  echo "|---|---|---|---|---|---|---|---|---|---|---|"
  for name in td3_a2_dense_her default; do
    for seed in $seeds; do
      run="$root/runs/reproduce/$name/seed$seed"
      for from in truth classical cnn; do
        dir="$run/eval_$from"
        if [ ! -f "$dir/eval.json" ]; then
          mkdir -p "$dir"
          "$agent" eval --checkpoint "$run/checkpoint" --target-from "$from" \
            --cnn-model "$out/cnn_2000.bin" --out "$dir" >"$dir/eval.log" 2>&1 ||
            { echo "eval $name seed $seed $from failed (see $dir/eval.log)" >&2; continue; }
        fi
        avg=$(sed -n 's/^average distance \([0-9.]*\) m.*/\1/p' "$dir/eval.log")
        declined=$(sed -n 's/.*episodes, \([0-9]*\) frames declined.*/\1/p' "$dir/eval.log")
        # eval.md's row: | algo | joints | reward | HER | avg d | 20 | 15 | 10 | 7 | 5 | 3 | 2 | 1 | episodes |
        awk -F'|' -v n="$name" -v s="$seed" -v f="$from" -v a="$avg" -v d="${declined:--}" \
          'NR == 3 {printf "| %s | %s | %s | %s |%s|%s|%s|%s|%s|%s| %s |\n", n, s, f, a, $9, $10, $11, $12, $13, $14, d}' \
          "$dir/eval.md"
      done
    done
  done
} >"$rows"
cat "$rows"
