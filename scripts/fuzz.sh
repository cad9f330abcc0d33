#!/usr/bin/env bash
# Fuzzes one target (fuzz/TARGET_fuzz.cc) with libFuzzer for SECONDS: clang, AddressSanitizer
# and UndefinedBehaviorSanitizer, in build-fuzz/. It starts from the corpus in the repo
# (fuzz/corpus/TARGET/) and keeps what it finds in build-fuzz/corpus/TARGET/ (merge inputs worth
# keeping into the repo's corpus by hand, with the fix they found). Crashes are written to
# build-fuzz/crashes/TARGET/; the run fails on the first one. Prints the executions run.
# With RUNS it stops after that many executions, or after SECONDS, whichever comes first.
# Usage: scripts/fuzz.sh TARGET SECONDS [RUNS]     targets: ls fuzz/*_fuzz.cc
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${1:?usage: scripts/fuzz.sh TARGET SECONDS}"
seconds="${2:?usage: scripts/fuzz.sh TARGET SECONDS [RUNS]}"
runs="${3:--1}"
build="${REACH_FUZZ_BUILD:-$root/build-fuzz}"
if [ ! -f "$root/fuzz/${target}_fuzz.cc" ]; then
  echo "no fuzz target $target; there are: $(cd "$root/fuzz" && ls ./*_fuzz.cc | sed 's|./||; s|_fuzz.cc||' | tr '\n' ' ')" >&2
  exit 2
fi

"$root/scripts/install-deps.sh"
if ! command -v clang++ >/dev/null; then
  apt-get install -y --no-install-recommends clang libclang-rt-14-dev >/dev/null
fi
# One configure and build at a time per build folder: two fuzz.sh runs started together raced
# in CMake's configure step (one truncated the generated version.h). The fuzzing itself runs
# outside the lock, so targets still fuzz side by side.
mkdir -p "$build"
exec 9>"$build/.fuzz-build.lock"
flock 9
# Clang's warnings differ from GCC's: not errors here (the GCC build keeps -Werror).
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DREACH_FUZZ=ON -DREACH_SANITIZE=address,undefined -DREACH_BUILD_TESTS=OFF \
  -DREACH_BUILD_BENCH=OFF -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" >/dev/null
cmake --build "$build" -j "${REACH_JOBS:-$(nproc)}" --target "${target}_fuzz"
flock -u 9

corpus="$build/corpus/$target"
crashes="$build/crashes/$target"
mkdir -p "$corpus" "$crashes"
export ASAN_OPTIONS="detect_leaks=1:halt_on_error=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# 2 GB of memory and 1 GB per allocation at most: a file that asks for more is a finding.
status=0
t0=$SECONDS
"$build/bin/${target}_fuzz" -max_total_time="$seconds" -runs="$runs" -timeout=10 -rss_limit_mb=2048 \
  -malloc_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$crashes/" \
  "$corpus" "$root/fuzz/corpus/$target" >"$build/$target.log" 2>&1 || status=$?
grep -E "^(#[0-9]+ +(INITED|DONE)|stat::number_of_executed_units|stat::average_exec_per_sec|==[0-9]+==ERROR|SUMMARY)" \
  "$build/$target.log" || true
if [ "$status" -eq 72 ]; then  # libFuzzer's exit code when interrupted (SIGINT/SIGTERM)
  echo "fuzz.sh $target: interrupted after $((SECONDS - t0)) s, no finding so far" >&2
  exit 1
fi
if [ "$status" -ne 0 ]; then
  echo "fuzz.sh $target: a finding (exit $status); see $build/$target.log and $crashes/" >&2
  exit 1
fi
echo "fuzz.sh $target: no finding in $((SECONDS - t0)) s"
