#!/usr/bin/env bash
# Installs every Debian package Reach needs to build, test and run (idempotent).
# Used by the README, .ci/run and the Dockerfiles. Run as root (or with sudo).
# --browser also installs what the browser tests of reach-web need (Chromium, Node.js).
set -euo pipefail

BUILD_PACKAGES=(
  build-essential cmake pkg-config git ca-certificates openssl
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libbullet-dev liburdfdom-dev libtinyxml-dev libeigen3-dev
  libpng-dev libopencv-dev libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  libcpp-httplib-dev libssl-dev
)
if [ "${1:-}" = "--browser" ]; then
  BUILD_PACKAGES+=(chromium)
  command -v npm >/dev/null || BUILD_PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${BUILD_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#BUILD_PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
