#!/bin/sh
# collect-libs.sh OUT BINARY...: copies the shared libraries the loader resolves for the
# binaries (all but the C and C++ runtimes, which every base image has) into OUT. Images get
# exactly what the executables load, not what the libraries' packages depend on beyond it
# (libopencv-core406 alone would pull Mesa and LLVM through libGLX's vendor: 200 MB that no
# Reach executable loads).
set -eu
out="$1"
shift
mkdir -p "$out"
for bin in "$@"; do
  ldd "$bin" | awk '/=> \// {print $3}'
done | sort -u \
  | grep -Ev '/(ld-linux|libc|libm|libpthread|libdl|librt|libstdc\+\+|libgcc_s)[.-]' \
  | while read -r lib; do cp -L "$lib" "$out/"; done
