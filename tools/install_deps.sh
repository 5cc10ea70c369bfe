#!/usr/bin/env bash
# Installs every Debian 12 package affordflow needs, by name. Idempotent: when all are present it
# only runs dpkg-query and exits (well under a second). Needs root (or sudo) only when installing.
set -euo pipefail

packages=(
  # build tools
  cmake ninja-build g++ pkg-config git
  # clang + libFuzzer runtime for the loader fuzz target; clang-format for style checks
  clang libclang-rt-14-dev clang-format
  # engine
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libspdlog-dev libtbb-dev
  # geometry, point clouds, images
  libeigen3-dev libpcl-dev libopencv-dev libnanoflann-dev libembree-dev libassimp-dev liboctomap-dev
  # simulator
  libode-dev
  # DDS transport + recordings
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libzstd-dev liblz4-dev
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install_deps: done"
