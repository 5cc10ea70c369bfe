#!/usr/bin/env bash
# Builds every fuzz target (tests/fuzz) with clang + libFuzzer (ASan/UBSan) and runs each for a
# bounded time on a corpus seeded from the test data and the hostile files
# (tests/data/hostile). A crash, a leak, a hang (-timeout), a single allocation over 256 MB
# (-malloc_limit_mb) or a resident set over 1 GB (-rss_limit_mb) is a finding: the target
# fails, and the reproducer is left in build-fuzz/findings/.
# Usage: tools/fuzz.sh [SECONDS [TARGET...]]
#   SECONDS: per target (default 10; the graph loader, the first target, gets three times as
#   long); TARGET: fuzz_pcd, fuzz_mcap, ... (default: every target built). Two targets run at a
#   time (AFFORDFLOW_FUZZ_JOBS).
set -uo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-10}"
shift || true
build=build-fuzz
# The fuzz preset: clang, -O1 with line tables for the reports' stack traces (tests/fuzz builds the
# learning code at -O0: half its compile time); only the libraries the targets need are built.
cmake --preset fuzz >/dev/null || exit 1
cmake --build --preset fuzz || exit 1

# corpus NAME FILE...: the target's seed corpus (files copied in, named by a hash of their bytes
# so that reruns add nothing twice); a PREFIX env variable is a byte written before each file.
corpus() {
  local dir="$build/corpus/$1"; shift
  mkdir -p "$dir"
  local f
  for f in "$@"; do
    [ -f "$f" ] || continue
    if [ -n "${PREFIX:-}" ]; then
      { printf "\\x$PREFIX"; head -c 65536 "$f"; } >"$dir/tmp"
    else
      head -c 65536 "$f" >"$dir/tmp"
    fi
    mv "$dir/tmp" "$dir/$(sha1sum <"$dir/tmp" | cut -c1-16)"
  done
}
H=tests/data/hostile
shopt -s nullglob
corpus fuzz_graph_loader graphs/*.yaml graphs/*/*.yaml graphs/*/*/*.yaml tests/data/graphs/*.yaml $H/graph/*
corpus fuzz_pcd tests/data/features/*.pcd $H/pcd/*
corpus fuzz_ply tests/data/features/*.ply $H/ply/*
corpus fuzz_image tests/data/features/*.png $H/image/*
corpus fuzz_csv $H/csv/* $H/dataset/*
corpus fuzz_json $H/json/*
corpus fuzz_dataset $H/dataset/*
corpus fuzz_npy $H/npy/* $H/model/seed_model/*.npy
corpus fuzz_model $H/model/*/model.json
corpus fuzz_mcap $H/mcap/*
corpus fuzz_cdr $H/cdr/*
# fuzz_mesh: the first byte picks the extension (.x .obj .stl .ply .off .dae .pcd).
i=0
for ext in x obj stl ply off dae pcd; do
  PREFIX=$(printf %02x $i) corpus fuzz_mesh $H/mesh/*."$ext" tests/data/features/*."$ext" \
    ../shared/data/thesis-tools/meshes/hoe0.x
  i=$((i + 1))
done
shopt -u nullglob

targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for t in fuzz_graph_loader fuzz_pcd fuzz_ply fuzz_image fuzz_csv fuzz_json fuzz_dataset \
      fuzz_npy fuzz_model fuzz_mcap fuzz_cdr fuzz_mesh; do
    [ -x "$build/bin/$t" ] && targets+=("$t")
  done
fi
mkdir -p "$build/findings" "$build/results"
export LSAN_OPTIONS="suppressions=$PWD/tools/sanitizers/lsan.supp:print_suppressions=0"
run_target() {  # TARGET: fuzz it; the verdict line goes to results/TARGET
  local t=$1 s=$seconds log="$build/$1.log" code=0
  [ "$t" = fuzz_graph_loader ] && s=$((seconds * 3))
  mkdir -p "$build/work/$t"  # a separate working corpus, so that the seeds stay as they are
  "$build/bin/$t" "$build/work/$t" "$build/corpus/$t" -max_total_time="$s" -timeout=10 \
    -rss_limit_mb=1024 -malloc_limit_mb=256 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$build/findings/$t-" >"$log" 2>&1 || code=$?
  local runs cov
  runs=$(grep -oE "stat::number_of_executed_units: *[0-9]+" "$log" | grep -oE "[0-9]+$" || echo "?")
  cov=$(grep -oE "cov: [0-9]+" "$log" | tail -n 1 | grep -oE "[0-9]+" || echo "?")
  if [ "$code" -ne 0 ]; then
    { echo "FAIL $t (exit $code, ${runs} runs): see $log"
      grep -E "ERROR|SUMMARY|Test unit written" "$log" | head -n 6; } >"$build/results/$t"
  else
    echo "ok   $t: ${s} s, ${runs} runs, coverage ${cov}, no crash, leak, hang or oversized allocation" \
      >"$build/results/$t"
  fi
}
# Two at a time (AFFORDFLOW_FUZZ_JOBS): each fuzzer is one process on one core.
jobs_max="${AFFORDFLOW_FUZZ_JOBS:-2}"
rm -f "$build"/results/*
for t in "${targets[@]}"; do
  while [ "$(jobs -rp | wc -l)" -ge "$jobs_max" ]; do wait -n; done
  run_target "$t" &
done
wait
status=0
for t in "${targets[@]}"; do
  cat "$build/results/$t"
  grep -q "^ok" "$build/results/$t" || status=1
done
exit $status
