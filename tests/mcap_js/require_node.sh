# Sourced by the @mcap/core tests: exits 77 (ctest SKIP) without Node.js, 1 without the pinned
# npm packages; sets HERE to this directory.
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: Node.js is not installed (apt-get install nodejs), so @mcap/core cannot be run"
  exit 77
fi
if [ ! -d "$HERE/node_modules/@mcap/core" ]; then
  echo "FAIL: $HERE/node_modules is missing: run tools/install_deps.sh (it runs npm ci there)"
  exit 1
fi
