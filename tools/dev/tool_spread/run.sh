#!/bin/bash
# How much the tools of each family differ from one another, in the thesis's tool set and in the
# procedural library: 15 shape descriptors measured identically on both sets of clouds (the
# thesis's PCDs, and the library exported by the CLI), per-family mean / std / CV and the mean
# pairwise difference D (stats.py). docs/simulator.md#tools quotes its summary.
#   bash tools/dev/tool_spread/run.sh [AFFORDFLOW_CLI] [THESIS_TOOLS_DIR] [OUT_DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cli=${1:-$here/../../../build/bin/affordflow}
thesis=${2:-$here/../../../../shared/data/thesis-tools}
out=${3:-$(mktemp -d)}
[ -d "$thesis/clouds" ] || { echo "no thesis tool set at $thesis (clouds/*.pcd)" >&2; exit 2; }
mkdir -p "$out/procedural"
for f in rake hoe hook shovel stick; do
  for i in 0 1 2 3 4 5 6 7 8 9; do
    "$cli" sim export --tool "$f$i" --out "$out/procedural/$f$i.pcd" > /dev/null
  done
done
cd "$here"
/usr/bin/python3 measure.py "$out/descriptors.csv" "$thesis/clouds" "$out/procedural" > /dev/null
/usr/bin/python3 stats.py "$out/descriptors.csv" procedural | tee "$out/spread.md" | sed -n '1,9p'
echo "tables: $out/spread.md"
