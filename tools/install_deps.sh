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
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools libzstd-dev liblz4-dev zlib1g-dev
  # tests and benchmarks; Node.js for the @mcap/core cross-check (tests/mcap_js); NumPy for the
  # model-file check (tests/unit/learning/model_numpy_test.py reads saved models as a user would)
  libgtest-dev libgmock-dev libbenchmark-dev nodejs python3-numpy
  # the Python module (pybind11 against Debian's python3 and numpy) and its pytest suite; the
  # examples plot with matplotlib and compare a scikit-learn regressor (examples/python)
  pybind11-dev python3-dev python3-pytest python3-matplotlib python3-sklearn
  # the secure DDS profile's lab certificates (tools/dds_security/make_lab_pki.sh); the tests'
  # simulated hosts (network namespaces: ip, unshare; packet loss: nft)
  openssl iproute2 util-linux nftables
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm comes with nodejs from some repositories (NodeSource) and as its own package in Debian.
if ! command -v npm >/dev/null 2>&1 && ! printf '%s\n' "${missing[@]}" | grep -qx nodejs; then
  missing+=(npm)
fi

# The @mcap/core cross-check's npm packages (pinned by tests/mcap_js/package-lock.json): installed
# here, never at build time. Skipped when node_modules is newer than the lock file.
install_mcap_js() {
  local dir
  dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/tests/mcap_js"
  [ -f "$dir/package-lock.json" ] || return 0
  if ! command -v npm >/dev/null 2>&1; then
    echo "install_deps: npm not found; the @mcap/core cross-check will fail until it is installed"
    return 0
  fi
  local stamp="$dir/node_modules/.affordflow-installed"
  if [ -f "$stamp" ] && [ "$stamp" -nt "$dir/package-lock.json" ]; then return 0; fi
  echo "install_deps: npm ci in tests/mcap_js"
  (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error) && touch "$stamp"
}

if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages present"
  install_mcap_js
  exit 0
fi

echo "install_deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
install_mcap_js
echo "install_deps: done"
