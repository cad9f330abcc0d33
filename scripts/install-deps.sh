#!/usr/bin/env bash
# Installs every Debian package Reach needs to build, test and run (idempotent).
# Used by the README, .ci/run and the Dockerfiles. Run as root (or with sudo).
# --browser also installs what the browser tests of reach-web need (Chromium, Node.js).
# --python also installs what the tests of the Python package need (python/tests): gRPC,
# protobuf, NumPy and pytest for reach_env; torch, cloudpickle, pandas and matplotlib for
# stable-baselines3 (its logger imports pandas and matplotlib whenever SAC is imported), and
# OpenBLAS for torch's matrix products. Debian 12 has no gymnasium or stable-baselines3: pip
# install them, or put their source trees on PYTHONPATH (python/CMakeLists.txt finds them in
# ../shared/python).
# Usage: install-deps.sh [--browser] [--python]
set -euo pipefail

BUILD_PACKAGES=(
  build-essential cmake pkg-config git ca-certificates openssl
  libgrpc++-dev protobuf-compiler-grpc libprotobuf-dev protobuf-compiler grpc-proto
  libbullet-dev liburdfdom-dev libtinyxml-dev libeigen3-dev
  libpng-dev libjpeg-dev libopencv-dev libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libegl-dev libgl-dev libopengl-dev libegl-mesa0 libgl1-mesa-dri
  libcpp-httplib-dev libssl-dev
)
for option in "$@"; do
  case "$option" in
    --browser)
      BUILD_PACKAGES+=(chromium)
      command -v npm >/dev/null || BUILD_PACKAGES+=(nodejs npm)
      ;;
    --python)
      BUILD_PACKAGES+=(python3 python3-grpcio python3-protobuf python3-numpy python3-pytest
                       python3-torch python3-cloudpickle python3-pandas python3-matplotlib
                       libopenblas0-pthread python3-pip python3-setuptools python3-wheel)
      ;;
    *)
      echo "usage: install-deps.sh [--browser] [--python]" >&2
      exit 2
      ;;
  esac
done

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
