#!/usr/bin/env bash
# The whole test suite under the sanitizers, beyond what fits CI's 30 minutes on two cores:
#   asan  every target built with ASan + UBSan (clang, -O1; preset `asan`, build-asan/) and every
#         unit and integration test it has, the main experiment's parts at small sizes
#         (AFFORDFLOW_TEST_SMALL=1; their figures' limits are the release run's);
#   tsan  the engine, the scheduler, the core nodes, the simulator, DDS with process edges and
#         the simulator service built with ThreadSanitizer (preset `tsan`, build-tsan/), and the
#         suites labelled `threads` (engine_tests, dds_tests).
# CI (tools/test.sh) runs the `asan-ci` subset of the first; this runs both whole. Each build
# takes about 20 minutes from nothing on two cores, the ASan tests about 25 (docs/testing.md).
# Usage: tools/sanitize.sh [asan|tsan|all]   (default all); exits non-zero when anything fails.
set -uo pipefail
cd "$(dirname "$0")/.."
what="${1:-all}"
case "$what" in asan | tsan | all) ;; *) echo "usage: tools/sanitize.sh [asan|tsan|all]" >&2; exit 2 ;; esac
failed=()
run_preset() {  # run_preset PRESET
  local p="$1"
  echo "==== $p: build"
  if ! { cmake --preset "$p" >/dev/null && cmake --build --preset "$p"; }; then
    failed+=("$p build"); return
  fi
  echo "==== $p: tests"
  mkdir -p "build-$p"
  ctest --preset "$p" -j2 2>&1 | tee "build-$p/ctest.log"
  [ "${PIPESTATUS[0]}" -eq 0 ] || failed+=("$p tests")
}
[ "$what" = tsan ] || run_preset asan
[ "$what" = asan ] || run_preset tsan
if [ ${#failed[@]} -gt 0 ]; then echo "failed: ${failed[*]}"; exit 1; fi
echo "sanitize: every test passed"
