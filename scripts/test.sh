#!/usr/bin/env bash
# Sets up a fresh machine (Debian packages), builds everything (the same build/ and flags as
# scripts/train.sh, so after it only the tests and benchmarks are built) and runs the whole
# test suite (unit + integration tests against a real headless reach-server, and reach-web's
# page in headless Chromium: the browser and the page's npm packages are installed too).
# Usage: scripts/test.sh [build-dir]      (default: build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
jobs="${REACH_JOBS:-$(nproc)}"

"$root/scripts/install-deps.sh" --browser
"$root/scripts/setup-web.sh"
REACH_JOBS="$jobs" "$root/scripts/setup.sh" "$build"
# Integration tests start their own servers on free ports; run them one at a time so that
# timing-sensitive checks are not starved on a 2-core machine.
# The browser test may not skip itself here: everything it needs was just installed.
REACH_REQUIRE_BROWSER=1 ctest --test-dir "$build" --output-on-failure --timeout 600
