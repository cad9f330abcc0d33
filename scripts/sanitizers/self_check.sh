#!/usr/bin/env bash
# Proves that the sanitizer, with the options scripts/sanitize.sh exports, still reports: a
# planted heap overflow (asan) or data race (tsan) must fail with a report, else the suite's
# "no reports" would mean nothing.
# Usage: scripts/sanitizers/self_check.sh asan|tsan   (with sanitize.sh's *SAN_OPTIONS set)
set -euo pipefail
kind="$1"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
case "$kind" in
  asan)
    flag="address,undefined"
    cat >"$dir/bug.cc" <<'CC'
#include <vector>
int main(int argc, char**) { std::vector<int> v(4); return v.data()[argc + 3]; }
CC
    ;;
  tsan)
    flag="thread"
    cat >"$dir/bug.cc" <<'CC'
#include <thread>
int shared = 0;
int main() {
  std::thread t([] { ++shared; });
  ++shared;
  t.join();
  return shared == 7;
}
CC
    ;;
esac
c++ -std=c++20 -O1 -g -fsanitize="$flag" -fno-omit-frame-pointer "$dir/bug.cc" -o "$dir/bug" -pthread
if "$dir/bug" >"$dir/log" 2>&1; then
  echo "self_check.sh $kind: the planted bug went unreported; the sanitizer's options hide it" >&2
  exit 1
fi
grep -q "ERROR: AddressSanitizer\|WARNING: ThreadSanitizer" "$dir/log" || {
  echo "self_check.sh $kind: the planted bug failed without a sanitizer report:" >&2
  cat "$dir/log" >&2
  exit 1
}
echo "self_check.sh $kind: the planted bug is reported"
