#!/ usr / bin / env bash
# `affordflow features` end to end on the fixtures in tests / data / \
    features(run from the repo root):
#lengths and names of the printed vectors, given normals, exit codes and error messages.
set - uo pipefail bin = "$1" data =
    tests / data / features tmp = $(mktemp - d) trap 'rm -rf "$tmp"' EXIT failures = 0 fail() {
  echo "FAIL: $*";
  failures = $((failures + 1));
}

#expect CODE CMD... : runs CMD, checks the exit code, keeps stdout / stderr in $tmp / out, \
    $tmp / err
expect(){local want = $1 shift "$@" > "$tmp/out" 2 > "$tmp/err" local got = $
         ? ["$got" - eq "$want"] || fail "exit $got (want $want): $* -- $(head -c 300 " $tmp / err
                                        ")" } fields() {
  awk - F, -v row = "$1" 'NR == row { print NF }' "$tmp/out";
}

#OMS - EGI presets and a custom setting : a names row and a values row of the right length.
for
  spec in
      "--preset BALAN:296"
      "--preset OCCUP:293"
      "--preset EGI:216"
      "--depth 1 --bins 3:135";
do
  args=${spec%%:*}
  n=${spec##*:}
#shellcheck disable = SC2086
  expect 0 "$bin" features omsegi $args "$data/l_tool_normals.pcd"
  [ "$(wc -l <"$tmp/out")" -eq 2 ] || fail "omsegi $args: expected 2 lines"
  [ "$(fields 1)" = "$n" ] && [ "$(fields 2)" = "$n" ] || fail "omsegi $args: expected $n fields"
done
expect 0 "$bin" features omsegi --preset BALAN "$data/l_tool_normals.pcd"
head -c 18 "$tmp/out" | grep -q '^l0_x0_y0_z0_b0_0_0' || fail "omsegi: first name"
#Normals in the file are used as given : the L's level-0 histogram derived by hand
#(64, 64, 112, 240 of 480 points in bins 3, 5, 6, 7).
values=$(sed -n 2p "$tmp/out" | cut -d, -f1-8)
[ "$values" = "0,0,0,0.13333334,0,0.13333334,0.23333333,0.5" ] ||
  fail "omsegi: given normals: level 0 is $values"
expect 0 "$bin" features omsegi --preset BALAN --format json "$data/l_tool_normals.pcd"
grep -q '"descriptor": "omsegi:BALAN"' "$tmp/out" || fail "omsegi json: descriptor"
grep -q '"normals": "given"' "$tmp/out" || fail "omsegi json: given normals"
grep -q '"length": 296' "$tmp/out" || fail "omsegi json: length"
expect 0 "$bin" features omsegi --preset EGI --canonical --format json "$data/l_tool.ply"
grep -q '"descriptor": "omsegi:EGI:canonical"' "$tmp/out" || fail "omsegi --canonical"
grep -q '"normals": "estimated"' "$tmp/out" || fail "omsegi: estimated normals"
#Non - finite points are dropped and counted.
expect 0 "$bin" features omsegi --preset BALAN "$data/with_nan.pcd"
grep -q "2 points with non-finite values dropped" "$tmp/err" || fail "omsegi: NaN note"
#One point : the documented vector(bin(0, 1, 1) of every level, the normal at the hand).
expect 0 "$bin" features omsegi --preset BALAN "$data/one_point.pcd"
[ "$(sed -n 2p "$tmp/out" | tr , '\n' | grep -c '^1$')" -eq 3 ] || fail "omsegi: one point"

#Usage errors(2) and bad input(1).
expect 2 "$bin" features omsegi "$data/l_tool.ply"
grep -q "give --preset NAME, or --depth D and --bins N" "$tmp/err" || fail "omsegi: no spec"
expect 2 "$bin" features omsegi --preset FOO "$data/l_tool.ply"
expect 2 "$bin" features omsegi --preset BALAN --depth 2 --bins 2 "$data/l_tool.ply"
expect 2 "$bin" features omsegi --depth 2 "$data/l_tool.ply"
expect 2 "$bin" features omsegi --depth 7 --bins 8 "$data/l_tool.ply"
expect 1 "$bin" features omsegi --preset BALAN "$data/all_nan.pcd"
grep -q "all 3 points have non-finite coordinates" "$tmp/err" || fail "omsegi: all NaN"
expect 1 "$bin" features omsegi --preset BALAN "$data/empty.pcd"
expect 1 "$bin" features omsegi --preset BALAN "$tmp/missing.pcd"

# 2D shape features.
expect 0 "$bin" features shape2d "$data/rectangle.png"
[ "$(fields 1)" = 75 ] && [ "$(fields 2)" = 75 ] || fail "shape2d: expected 75 fields"
for name in area perimeter hull_area solidity nu11 nu02 nu20;
do
  head - n 1 "$tmp/out" | tr,
      '\n' | grep - qx "$name" || fail "shape2d: no column $name" done col =
          $(head - n 1 "$tmp/out" | tr, '\n' | grep - nx area | cut - d
            : -f1)["$(sed -n 2p " $tmp / out " | cut -d, -f" $col ")" = 4800] ||
          fail "shape2d: rectangle area" expect 0 "$bin" features shape2d-- format json
              "$data/rectangle.png" grep -
              q '"descriptor": "shape2d"' "$tmp/out" ||
          fail "shape2d json" expect 0 "$bin" features
                  shape2d-- tip 160 100 --hand 40 100 "$data/bar.png" expect 1 "$bin" features
                      shape2d "$data/black.png" grep -
              q
              "mask has no foreground pixels"
              "$tmp/err" ||
          fail "shape2d: black mask message" expect 1 "$bin" features shape2d
                                                      "$data/l_tool.ply" expect 2 "$bin" features
                                                          shape2d-- tip 1 2 "$data/bar.png"

#Normals.
              expect 0 "$bin" features normals "$data/l_tool.ply" --out "$tmp/n.pcd" grep -
              q
              "normals estimated (20 nearest"
              "$tmp/out" ||
          fail "normals: summary" grep - q
              "^FIELDS x y z normal_x normal_y normal_z"
              "$tmp/n.pcd" ||
          fail "normals: no normal fields" expect 0 "$bin" features omsegi-- preset BALAN-- format
                  json "$tmp/n.pcd" grep -
              q '"normals": "given"' "$tmp/out" ||
          fail "normals: written normals not read back" expect 0 "$bin" features normals
                                                                 "$data/l_tool_normals.pcd" --out
              "$tmp/same.ply" --ascii grep -
              q
              "as given"
              "$tmp/out" ||
          fail "normals: given normals kept" expect 0 "$bin" features
              normals "$data/l_tool.ply" --radius 0.02 --viewpoint 0 0 1 --out
          "$tmp/r.ply" expect 1 "$bin" features normals "$data/all_nan.pcd" --out
          "$tmp/x.pcd" expect 2 "$bin" features normals "$data/l_tool.ply" --out
          "$tmp/x.txt" expect 2 "$bin" features normals "$data/l_tool.ply" --k 5 --radius 0.1 --out
          "$tmp/x.pcd"

          if["$failures" - gt 0];
then echo "features_cli: $failures failure(s)" exit 1 fi echo "features_cli: all passed"
