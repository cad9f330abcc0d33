#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds everything (the same build/ and flags as
# scripts/train.sh, so after it only the tests and benchmarks are built) and runs the whole
# test suite (unit + integration tests against a real headless reach-server, reach-web's
# page in headless Chromium: the browser and the page's npm packages are installed too, and
# the Python package's pytest suite, with its Debian packages).
# Usage: scripts/test.sh [build-dir]      (default: build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
jobs="${REACH_JOBS:-$(nproc)}"

"$root/scripts/install-deps.sh" --browser --python
"$root/scripts/setup-web.sh"
REACH_JOBS="$jobs" "$root/scripts/setup.sh" "$build"
# The Python package's tests (python/CMakeLists.txt decided at configure time how they run).
python_status="$(sed -n 's/^REACH_PYTHON_TESTS_STATUS:INTERNAL=//p' "$build/CMakeCache.txt")"
if ! grep -q '^REACH_BUILD_PYTHON_TESTS:BOOL=ON' "$build/CMakeCache.txt"; then
  python_status="skipped: configured with REACH_BUILD_PYTHON_TESTS=OFF"
fi
echo "test.sh: Python tests ${python_status:-skipped: not configured}"
# Integration tests start their own servers on free ports; run them one at a time so that
# timing-sensitive checks are not starved on a 2-core machine.
# The browser test may not skip itself here: everything it needs was just installed.
REACH_REQUIRE_BROWSER=1 ctest --test-dir "$build" --output-on-failure --timeout 600
