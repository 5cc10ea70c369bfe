#!/usr/bin/env bash
# The main job, from a fresh clone: install what is missing, build (Release), run the main graph.
# Usage: tools/run.sh [GRAPH] [affordflow run options...]
# Until the thesis's main experiment graph exists, the default graph is the cloud example.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
cmake --preset release >/dev/null
cmake --build --preset release
graph="${1:-graphs/examples/crop_clouds.yaml}"
shift || true
exec build/bin/affordflow run "$graph" "$@"
