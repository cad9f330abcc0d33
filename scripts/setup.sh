#!/usr/bin/env bash
# The first step every README command shares: Debian packages, configure (Release, warnings
# as errors), build. Every command configures build/ with the same flags, so the second one
# builds only what the first did not (a changed flag would rebuild everything).
# Usage: scripts/setup.sh BUILD_DIR [TARGET...]      (no target: everything)
# REACH_CMAKE_ARGS adds configure flags (e.g. -DREACH_BUILD_TESTS=OFF); REACH_JOBS sets -j
# (default 2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$1"
shift

"$root/scripts/install-deps.sh"
# shellcheck disable=SC2086  # REACH_CMAKE_ARGS is a list of flags
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DREACH_WERROR=ON ${REACH_CMAKE_ARGS:-}
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j "${REACH_JOBS:-2}" "${targets[@]}"
