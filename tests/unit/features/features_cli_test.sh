#!/usr/bin/env bash
# `affordflow features` end to end: vector lengths, normals used as given, named 2D features of a
# rectangle against their closed forms, exit codes and messages on bad input.
# Usage: features_cli_test.sh path/to/affordflow   (run from the project root)
set -u
AF="$1"
D=tests/data/features
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fail=1; }

expect() {  # expect NAME RC PATTERN -- command...
  local name=$1 rc=$2 pattern=$3
  shift 4
  "$@" >"$TMP/out" 2>"$TMP/err"
  local got=$?
  if [ "$got" != "$rc" ]; then bad "$name: exit $got, expected $rc"; cat "$TMP/err"; return; fi
  if ! grep -qE -- "$pattern" "$TMP/out" "$TMP/err"; then
    bad "$name: output does not match /$pattern/"; cat "$TMP/out" "$TMP/err"; return
  fi
  ok "$name"
}

json_check() {  # json_check NAME PYTHON-EXPRESSION(d) -- command...
  local name=$1 expr=$2
  shift 3
  if ! "$@" >"$TMP/j" 2>"$TMP/err"; then bad "$name: exit code"; cat "$TMP/err"; return; fi
  if python3 -c "
import json, math, sys
d = json.load(open('$TMP/j'))
v = dict(zip(d.get('names', []), d.get('values', [])))
finite = all(math.isfinite(x) for x in d.get('values', []))
sys.exit(0 if ($expr) else 1)"; then ok "$name"; else bad "$name"; head -c 600 "$TMP/j"; echo; fi
}

json_check "BALAN from given normals" \
  "d['length'] == 296 and len(d['values']) == 296 and d['normals'] == 'given' and finite" -- \
  "$AF" features omsegi --preset BALAN "$D/l_tool_normals.pcd" --format json
json_check "BALAN with estimated normals" "d['length'] == 296 and d['normals'] == 'estimated'" -- \
  "$AF" features omsegi --preset BALAN "$D/l_tool.ply" --format json
json_check "OCCUP length 293, binary" \
  "d['length'] == 293 and all(x in (0.0, 1.0) for x in d['values'])" -- \
  "$AF" features omsegi --preset OCCUP "$D/l_tool_normals.pcd" --format json
json_check "EGI length 216, sums to 1" "d['length'] == 216 and abs(sum(d['values']) - 1) < 1e-5" -- \
  "$AF" features omsegi --preset EGI "$D/l_tool_normals.pcd" --format json
json_check "custom D=1 N=3: (1 + 4) * 27 values" "d['length'] == 135 and d['depth'] == 1" -- \
  "$AF" features omsegi --depth 1 --bins 3 "$D/l_tool.ply" --format json
json_check "NaN points dropped and counted" "d['dropped_non_finite'] == 2 and finite" -- \
  "$AF" features omsegi --preset OCCUP "$D/with_nan.pcd" --format json
json_check "one point: a defined vector" "d['length'] == 293 and finite" -- \
  "$AF" features omsegi --preset OCCUP "$D/one_point.pcd" --format json

# CSV: a header of names and one row of as many values.
if "$AF" features omsegi --preset BALAN "$D/l_tool_normals.pcd" >"$TMP/csv" 2>"$TMP/err" &&
    [ "$(sed -n 1p "$TMP/csv" | tr ',' '\n' | wc -l)" = 296 ] &&
    [ "$(sed -n 2p "$TMP/csv" | tr ',' '\n' | wc -l)" = 296 ] &&
    sed -n 1p "$TMP/csv" | grep -q '^l0_x0_y0_z0_b0_0_0,'; then
  ok "CSV header and row"
else bad "CSV header and row"; head -c 300 "$TMP/csv"; fi

# A 120 x 40 px rectangle: area 4800, perimeter 320, solidity 1, nu20 = w^2 / 12A = 0.25,
# nu02 = h^2 / 12A = 1/36, nu11 = 0.
json_check "rectangle closed forms" \
  "d['length'] == 75 and v['area'] == 4800 and v['perimeter'] == 320 and v['solidity'] == 1 and abs(v['nu20'] - 0.25) < 1e-6 and abs(v['nu02'] - 1/36) < 1e-6 and abs(v['nu11']) < 1e-9 and finite" -- \
  "$AF" features shape2d "$D/rectangle.png" --format json

"$AF" features normals "$D/l_tool.ply" --out "$TMP/n.pcd" >"$TMP/out" 2>&1
if grep -q "^FIELDS x y z normal_x normal_y normal_z" "$TMP/n.pcd" 2>/dev/null &&
    grep -q "^POINTS 480" "$TMP/n.pcd"; then ok "normals written"; else bad "normals written"; cat "$TMP/out"; fi
json_check "written normals are used as given" "d['normals'] == 'given'" -- \
  "$AF" features omsegi --preset BALAN "$TMP/n.pcd" --format json

expect empty-cloud 1 "empty.pcd: file contains no points" -- \
  "$AF" features omsegi --preset BALAN "$D/empty.pcd"
expect all-nan 1 "all 3 points have non-finite coordinates" -- \
  "$AF" features omsegi --preset BALAN "$D/all_nan.pcd"
expect black-mask 1 "mask has no foreground pixels" -- "$AF" features shape2d "$D/black.png"
expect unknown-preset 2 "unknown preset 'NOPE'" -- \
  "$AF" features omsegi --preset NOPE "$D/l_tool.ply"
expect missing-file 1 "no such file" -- "$AF" features omsegi --preset BALAN "$TMP/none.pcd"

exit $fail
