#!/usr/bin/env bash
# The test suite under sanitizers, each in a build folder of its own:
#   asan  AddressSanitizer + UndefinedBehaviorSanitizer (leaks included), the whole suite;
#   tsan  ThreadSanitizer on the concurrent parts: the service (its thread pool, the renderer
#         thread, sessions touched from many RPCs at once), async stepping, the learner's second
#         thread (ForkJoin: the twin critics and refinements) and GrpcVecEnv.
# Any report fails the run (halt_on_error, no recovery). Suppressions live in
# scripts/sanitizers/, each with the reason beside it.
# --skip-learning (asan): without the 26 learning tests (agents trained until they meet a
# success rate, on the toy arm or from frames: under ASan they take most of the suite's time on
# 2 cores, some 20 minutes, running code the shorter tests run too); what .ci/run uses. The
# whole suite: without it.
# Usage: scripts/sanitize.sh asan|tsan [--skip-learning] [build-dir]
#        (default build-dir: build-asan / build-tsan)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
kind="${1:?usage: scripts/sanitize.sh asan|tsan [--skip-learning] [build-dir]}"
shift
skip=()
if [ "${1:-}" = "--skip-learning" ]; then
  # The tests that train an agent until it meets a success rate, and their generic-GEMM twins.
  skip=(-E 'PixelActor\.(Learns|Symmetric)|SolvesOneStepToyArm|SacWithCloningSolves|StillLearns|StillSolves|MissesFarLess|RefinedExplorationActs|Td3WithHerLearnsToReach|LatentAgent\.TrainsOnFrames|LearnsOnReachServer')
  shift
fi
supp="$root/scripts/sanitizers"
case "$kind" in
  asan)
    sanitize="address,undefined"
    # The benchmarks add build time and no coverage.
    targets=()
    export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1"
    export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:suppressions=$supp/ubsan.supp"
    export LSAN_OPTIONS="suppressions=$supp/lsan.supp:print_suppressions=0"
    ;;
  tsan)
    sanitize="thread"
    targets=(--target service_test --target rl_test --target agent_env_test --target reach-server)
    # Debian's gRPC, Abseil, Protobuf and OpenSSL are not built with -fsanitize=thread: TSan
    # sees their memory accesses only through its interceptors (memcpy, malloc, ...) and none of
    # their synchronisation, so every hand-off inside them reads as a race (some 1800 reports in
    # service_test alone). ignore_noninstrumented_modules keeps the interceptors to accesses
    # from Reach's own (instrumented) code; what remains of gRPC's is in tsan.supp.
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1:suppressions=$supp/tsan.supp"
    ;;
  *)
    echo "usage: scripts/sanitize.sh asan|tsan [build-dir]" >&2
    exit 2
    ;;
esac
build="${1:-$root/build-$kind}"

"$root/scripts/install-deps.sh"
# The sanitizer itself, with these options, must report a planted bug.
"$root/scripts/sanitizers/self_check.sh" "$kind"
# -O1 -g1: reports with line numbers at a build time that fits CI on 2 cores. No Python tests:
# they check the Python package, whose code no sanitizer sees; the server's RPCs they call are
# the ones service_test covers here, and their deadlines and learning budget assume a Release
# server.
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DREACH_WERROR=ON \
  -DREACH_BUILD_BENCH=OFF -DREACH_BUILD_PYTHON_TESTS=OFF -DREACH_SANITIZE="$sanitize" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1"
cmake --build "$build" -j "${REACH_JOBS:-$(nproc)}" "${targets[@]}"
if [ "$kind" = asan ]; then
  ctest --test-dir "$build" --output-on-failure --timeout 1200 "${skip[@]}"
else
  "$build/bin/service_test"
  "$build/bin/agent_env_test"
  "$build/bin/rl_test" --gtest_filter='OverlappedCollection.*:Determinism.*:ForkJoin.*:SecondThread.*'
fi
echo "sanitize.sh $kind: the suite passed with no reports"
