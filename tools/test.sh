#!/usr/bin/env bash
# Everything CI checks, from a fresh clone: install what is missing, build with warnings as
# errors and run every test; then the ASan/UBSan build and every test it has; then fuzz every
# reader of outside bytes for a bounded time; then the formatting check. Exits non-zero when
# anything fails.
# Usage: tools/test.sh            (AFFORDFLOW_FUZZ_SECONDS=6 per fuzz target by default)
set -uo pipefail
cd "$(dirname "$0")/.."
fuzz_seconds="${AFFORDFLOW_FUZZ_SECONDS:-6}"
failed_steps=()
passed=0
failed=0
skipped=0
skipped_names=()
step() { echo; echo "==== $*"; }

count_ctest() {  # adds a ctest log's counts to the totals
  local line
  line=$(grep -E "tests passed, [0-9]+ tests failed out of [0-9]+" "$1" | tail -n 1)
  if [ -n "$line" ]; then
    local f n
    f=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\1/' <<<"$line")
    n=$(sed -E 's/.* ([0-9]+) tests failed out of ([0-9]+).*/\2/' <<<"$line")
    # ctest counts a skipped test (GTEST_SKIP, e.g. without ../shared) among those that passed:
    # it is neither here.
    local s
    mapfile -t names < <(grep -E '^[[:space:]]*[0-9]+ - .* \(Skipped\)$' "$1" |
                         sed -E 's/^[[:space:]]*[0-9]+ - (.*) \(Skipped\)$/\1/')
    s=${#names[@]}
    skipped_names+=("${names[@]}")
    passed=$((passed + n - f - s))
    failed=$((failed + f))
    skipped=$((skipped + s))
  else
    failed=$((failed + 1))
  fi
}

step "install dependencies"
bash tools/install_deps.sh || exit 1

step "release build (warnings as errors) and tests; the sanitizer build beside the tests"
release_built=0
if cmake --preset ci >/dev/null && cmake --build --preset ci; then release_built=1; fi
# The ASan build starts now at the lowest priority: it takes the cycles the tests leave idle
# (waiting on processes, the simulated network and timeouts) and slows them little. Its output
# goes to build-asan-ci/build.log.
asan_pid=""
if cmake --preset asan-ci >/dev/null; then
  nice -n 19 cmake --build --preset asan-ci >build-asan-ci/build.log 2>&1 &
  asan_pid=$!
fi
if [ "$release_built" = 1 ]; then
  ctest --preset ci -j2 2>&1 | tee build/ctest.log
  [ "${PIPESTATUS[0]}" -eq 0 ] || failed_steps+=("release tests")
  count_ctest build/ctest.log
else
  failed_steps+=("release build"); failed=$((failed + 1))
fi

step "ASan + UBSan build (every target of the preset) and every test it has"
# The sanitizer preset builds everything but the areas in its skip list (which keeps each area's
# build honest on its own), and CTest runs every test that build has (engine, node library,
# perception, simulator, scene, MCAP, the CLI on those areas) under the sanitizers. The fuzz
# build (next step) runs beside these tests at the lowest priority, as the ASan build did.
if [ -n "$asan_pid" ] && wait "$asan_pid"; then
  tail -n 2 build-asan-ci/build.log
  mkdir -p build-fuzz
  (nice -n 19 cmake --preset fuzz >/dev/null && nice -n 19 cmake --build --preset fuzz) \
    >build-fuzz/build.log 2>&1 &
  fuzz_build_pid=$!
  ctest --preset asan-ci -j2 2>&1 | tee build-asan-ci/ctest.log
  [ "${PIPESTATUS[0]}" -eq 0 ] || failed_steps+=("sanitizer tests")
  count_ctest build-asan-ci/ctest.log
  wait "$fuzz_build_pid" || { echo "the fuzz build failed:"; tail -n 30 build-fuzz/build.log; }
else
  [ -f build-asan-ci/build.log ] && tail -n 40 build-asan-ci/build.log
  failed_steps+=("sanitizer build"); failed=$((failed + 1))
fi

step "fuzz every reader (${fuzz_seconds} s each, the graph loader three times as long)"
mkdir -p build-fuzz
if bash tools/fuzz.sh "$fuzz_seconds" 2>&1 | tee build-fuzz/summary.log; then
  passed=$((passed + $(grep -c "^ok " build-fuzz/summary.log)))
else
  failed_steps+=("fuzz")
  failed=$((failed + $(grep -c "^FAIL " build-fuzz/summary.log) + 0))
  grep -q "^FAIL " build-fuzz/summary.log || failed=$((failed + 1))
fi

step "formatting (clang-format)"
mapfile -t sources < <(git ls-files '*.cpp' '*.h')
if clang-format --dry-run --Werror "${sources[@]}"; then passed=$((passed + 1)); else
  failed_steps+=("clang-format"); failed=$((failed + 1)); fi

echo
if [ ${#failed_steps[@]} -gt 0 ]; then echo "failed steps: ${failed_steps[*]}"; fi
if [ "$skipped" -gt 0 ]; then printf 'skipped: %s\n' "${skipped_names[@]}"; fi
echo "affordflow: $passed passed, $failed failed, $skipped skipped"
[ ${#failed_steps[@]} -eq 0 ] && [ "$failed" -eq 0 ]
