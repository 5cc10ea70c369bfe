#!/usr/bin/env bash
# The main job, from a fresh clone: install what is missing, build (Release), run the thesis's
# main experiment (graphs/experiments/drag_affordances.yaml: gather in the simulator, features,
# parallel SOMs + GRNN, RAND / 1OUT, action selection, report.md + pictures in the run directory).
# Usage: tools/run.sh [GRAPH] [affordflow run options...]
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/install_deps.sh
cmake --preset release >/dev/null
# Only what the main job needs: the CLI and the libraries it links, and the Python package
# (build/python: PYTHONPATH=build/python python3 -c "import affordflow"); no tests, no benchmarks.
cmake --build --preset release --target affordflow affordflow_python
graph="${1:-graphs/experiments/drag_affordances.yaml}"
shift || true
exec build/bin/affordflow run "$graph" "$@"
