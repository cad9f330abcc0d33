#!/usr/bin/env bash
# The first step every README command shares: Debian packages, configure (Release), build.
# Usage: scripts/setup.sh BUILD_DIR [TARGET...]      (no target: everything)
# REACH_CMAKE_ARGS adds configure flags (e.g. -DREACH_WERROR=ON); REACH_JOBS sets -j (default 2).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$1"
shift

"$root/scripts/install-deps.sh"
# shellcheck disable=SC2086  # REACH_CMAKE_ARGS is a list of flags
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release ${REACH_CMAKE_ARGS:-}
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j "${REACH_JOBS:-2}" "${targets[@]}"
