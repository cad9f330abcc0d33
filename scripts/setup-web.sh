#!/usr/bin/env bash
# The page's JavaScript libraries (three.js, urdf-loader, uPlot) and the browser tests'
# puppeteer-core, exactly as web/package-lock.json pins them (npm ci; idempotent).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
command -v npm >/dev/null || { echo "setup-web: npm is missing (scripts/install-deps.sh --browser)"; exit 1; }
stamp="$root/web/node_modules/.package-lock.json"
if [ -f "$stamp" ] && [ "$stamp" -nt "$root/web/package-lock.json" ]; then
  echo "setup-web: web/node_modules is up to date"
  exit 0
fi
(cd "$root/web" && npm ci --no-audit --no-fund --loglevel=error)
