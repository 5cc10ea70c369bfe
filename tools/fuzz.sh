#!/usr/bin/env bash
# Builds the graph-loader fuzz target with clang + libFuzzer (ASan/UBSan) and runs it for a
# bounded time on a corpus seeded from every graph file in the repository.
# Usage: tools/fuzz.sh [SECONDS]   (default 60; exit 0 = no crash, hang or leak found)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
build=build-fuzz
CC=clang CXX=clang++ cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAFFORDFLOW_BUILD_FUZZ=ON >/dev/null
ninja -C "$build" fuzz_graph_loader
corpus="$build/corpus"
mkdir -p "$corpus"
find graphs tests/data/graphs -name '*.yaml' -exec cp {} "$corpus/" \;
echo "fuzzing the graph loader for ${seconds} s"
log="$build/fuzz.log"
status=0
"$build/bin/fuzz_graph_loader" "$corpus" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=16384 -print_final_stats=1 -artifact_prefix="$build/" \
  >"$log" 2>&1 || status=$?
grep -E "DONE|stat::number_of_executed_units|ERROR|SUMMARY|Test unit written" "$log" || true
if [ "$status" -ne 0 ]; then
  echo "fuzz_graph_loader failed (exit $status); see $log and the reproducer in $build/" >&2
  exit "$status"
fi
echo "fuzz: no crash, hang or leak in ${seconds} s"
