#!/usr/bin/env bash
# End-to-end checks of the affordflow CLI: exit codes, golden diagnostics, example runs, SIGINT.
# Usage: cli_test.sh PATH/TO/affordflow   (run from the project root)
set -u
AF="$1"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
pass=0
fail=0
check() {  # check NAME COMMAND...: passes when the command succeeds
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
exit_code() { "$@" >"$TMP/out" 2>"$TMP/err"; echo $?; }

check "--version" test "$(exit_code "$AF" --version)" = 0

# Every shipped graph validates alone, the sub-graphs with interfaces (graphs/experiments/models/)
# included; each of those also validates as included.
mapfile -t shipped < <(find graphs -name '*.yaml' | sort)
check "shipped graphs exist" test "${#shipped[@]}" -gt 0
check "validate shipped graphs" test "$(exit_code "$AF" validate "${shipped[@]}")" = 0
for m in graphs/experiments/models/*.yaml; do
  m=$(basename "$m" .yaml)
  check "drag_affordances validates with models=$m" \
    test "$(exit_code "$AF" validate graphs/experiments/drag_affordances.yaml --set models="$m")" = 0
done

# A graph with interface inputs validates alone but does not run alone (nothing feeds them).
check "validate a sub-graph with inputs" test "$(exit_code "$AF" validate tests/data/graphs/valid-interface.yaml)" = 0
code=$(exit_code "$AF" run tests/data/graphs/valid-interface.yaml --out "$TMP/run-iface")
check "run of a graph with inputs exits 1" test "$code" = 1
check "run of a graph with inputs names them" grep -q "declares inputs (cloud, unused)" "$TMP/err"
check "run of a graph with inputs wrote nothing" test ! -e "$TMP/run-iface"

# Golden invalid cases: exit 1 and the pinned text.
for f in tests/data/graphs/invalid-*.yaml; do
  code=$(exit_code "$AF" validate "$f")
  check "validate $f exits 1" test "$code" = 1
  check "validate $f prints the pinned diagnostics" grep -qF -f "${f%.yaml}.expected" "$TMP/out"
  cmp_ok() { head -c "$(wc -c <"${f%.yaml}.expected")" "$TMP/out" | cmp -s - "${f%.yaml}.expected"; }
  check "validate $f output starts with the pinned text" cmp_ok
done
check "valid + invalid together exits 1" \
  test "$(exit_code "$AF" validate tests/data/graphs/valid-minimal.yaml tests/data/graphs/invalid-cycle.yaml)" = 1

# Usage errors exit 2.
check "validate without files exits 2" test "$(exit_code "$AF" validate)" = 2
check "unknown flag exits 2" test "$(exit_code "$AF" validate --bogus x.yaml)" = 2
check "bad --set exits 2" test "$(exit_code "$AF" validate tests/data/graphs/valid-minimal.yaml --set nonsense)" = 2

# --json diagnostics.
"$AF" validate --json tests/data/graphs/invalid-type-mismatch.yaml >"$TMP/json"
check "--json names the code" grep -q '"code": "type-mismatch"' "$TMP/json"
check "--json names the line" grep -q '"line": 5' "$TMP/json"

# Arbitrary bytes never crash the validator.
head -c 4096 /dev/urandom >"$TMP/random.yaml"
code=$(exit_code "$AF" validate "$TMP/random.yaml")
check "random bytes exit 1 (got $code)" test "$code" = 1

# nodes
check "nodes lists counter" sh -c "'$AF' nodes | grep -q '^counter'"
check "nodes TYPE --json" sh -c "'$AF' nodes crop_box --json | grep -q '\"name\": \"min\"'"
check "nodes unknown exits 1" test "$(exit_code "$AF" nodes countr)" = 1
check "nodes unknown suggests" grep -q "did you mean 'counter'" "$TMP/err"

# graph pictures
check "graph dot" sh -c "'$AF' graph graphs/examples/crop_clouds.yaml --format dot | grep -q digraph"
check "graph mermaid" sh -c "'$AF' graph graphs/examples/crop_clouds.yaml --format mermaid | grep -q flowchart"

# Runs of the example graphs.
for g in graphs/examples/*.yaml; do
  name=$(basename "$g" .yaml)
  extra=()  # replay_views plays what record_views (sorted before it) recorded
  [ "$name" = replay_views ] && extra=(--set "recording=$TMP/run-record_views/views.mcap")
  code=$(exit_code "$AF" run "$g" --out "$TMP/run-$name" --threads 2 "${extra[@]}")
  check "run $g exits 0 (got $code: $(tail -n 3 "$TMP/err"))" test "$code" = 0
  check "run $g wrote the resolved graph" test -s "$TMP/run-$name/graph.resolved.yaml"
  check "run $g wrote summary.json" grep -q '"ok": true' "$TMP/run-$name/summary.json"
done
check "crop_clouds wrote clouds" sh -c "ls '$TMP/run-crop_clouds/cropped/' | grep -q pcd"
check "crop_clouds wrote stats" grep -q "points,min_x" "$TMP/run-crop_clouds/stats.csv"

# A graph whose node fails: exit 1, the node named.
code=$(exit_code "$AF" run tests/data/graphs/valid-params-and-include.yaml --out "$TMP/run-fail")
check "run with a missing input file exits 1" test "$code" = 1
check "failure names the node" grep -q "node 'load/src' (cloud_file_source)" "$TMP/err"

# A run that does not validate runs nothing.
code=$(exit_code "$AF" run tests/data/graphs/invalid-cycle.yaml --out "$TMP/run-invalid")
check "run of an invalid graph exits 1" test "$code" = 1
check "run of an invalid graph wrote nothing" test ! -e "$TMP/run-invalid"

# Written paths stay in the run directory: leaving it is an error before anything runs, unless
# the run allows the directory; a symlink out of the run directory is refused when the node opens.
out_dir="$TMP/outside"
mkdir -p "$out_dir"
escape="{type: csv_sink, params: {path: ESCAPE}}"
cat >"$TMP/escape.yaml" <<YAML
nodes:
  count: {type: counter, params: {count: 3}}
  table: ${escape/ESCAPE/../outside/counts.csv}
edges:
  - {from: count.record, to: table.record}
YAML
code=$(exit_code "$AF" run "$TMP/escape.yaml" --out "$TMP/run-escape" --quiet)
check "a write out of the run directory exits 1 (got $code)" test "$code" = 1
check "... naming the node, the parameter and the path" grep -qF \
  "error: node 'table': parameter 'path': '../outside/counts.csv' leads outside the run directory" "$TMP/err"
check "... and nothing was written" test ! -e "$out_dir/counts.csv" -a ! -e "$TMP/run-escape"
code=$(exit_code "$AF" run "$TMP/escape.yaml" --out "$TMP/run-escape" --quiet --allow-write "$out_dir")
check "--allow-write DIR allows it (got $code)" test "$code" = 0
check "... and the file is written there" test -s "$out_dir/counts.csv"
sed "s|../outside/counts.csv|$out_dir/abs.csv|" "$TMP/escape.yaml" >"$TMP/absolute.yaml"
check "an absolute path is refused" test "$(exit_code "$AF" run "$TMP/absolute.yaml" --out "$TMP/run-abs" --quiet)" = 1
check "validate refuses it too" test "$(exit_code "$AF" validate "$TMP/absolute.yaml")" = 1
check "validate --allow-write allows it" \
  test "$(exit_code "$AF" validate "$TMP/absolute.yaml" --allow-write "$out_dir")" = 0
mkdir -p "$TMP/run-link"
ln -s "$out_dir" "$TMP/run-link/link"
sed "s|../outside/counts.csv|link/linked.csv|" "$TMP/escape.yaml" >"$TMP/linked.yaml"
code=$(exit_code "$AF" run "$TMP/linked.yaml" --out "$TMP/run-link" --quiet)
check "a symlink out of the run directory exits 1 (got $code)" test "$code" = 1
check "... saying so" grep -q "node 'table' (csv_sink) failed to open: 'link/linked.csv' leads outside the run directory through a symlink" "$TMP/err"
check "... and nothing was written through it" test ! -e "$out_dir/linked.csv"

# SIGINT ends an endless streaming graph cleanly.
"$AF" run graphs/examples/ticker.yaml --set count=0 --out "$TMP/run-sigint" >"$TMP/sig.out" 2>"$TMP/sig.err" &
pid=$!
sleep 1.5
kill -INT "$pid"
for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$pid" 2>/dev/null; then
  kill -KILL "$pid"
  check "SIGINT ends the run within 5 s" false
else
  wait "$pid"
  code=$?
  check "SIGINT exit code 0 (got $code)" test "$code" = 0
  check "SIGINT summary says interrupted" grep -q '"interrupted": true' "$TMP/run-sigint/summary.json"
  check "SIGINT flushed the table" test -s "$TMP/run-sigint/ticks.csv"
fi

# The simulator from the command line: same arguments, same bytes.
"$AF" sim drag --tool rake2 --phi 0 --theta 270 --seed 4 --json >"$TMP/d1"
"$AF" sim drag --tool rake2 --phi 0 --theta 270 --seed 4 --json >"$TMP/d2"
check "sim drag is repeatable" cmp -s "$TMP/d1" "$TMP/d2"
check "sim drag moves the cube" grep -q '"feasible": true' "$TMP/d1"
check "sim drag of an unknown tool exits 1" test "$(exit_code "$AF" sim drag --tool spoon1 --phi 0 --theta 0)" = 1

# Canonization: a library tool moved to another frame comes back canonical; a tool file in
# another frame is canonized before the simulator holds it.
"$AF" sim export --tool hook4 --out "$TMP/hook4.pcd" >/dev/null
python3 - "$TMP/hook4.pcd" "$TMP/hook4_moved.pcd" <<'PY'
import math, sys
lines = open(sys.argv[1]).read().split("\n")
data = lines.index(next(l for l in lines if l.startswith("DATA"))) + 1
c, s = math.cos(0.7), math.sin(0.7)
out = []
for l in lines[data:]:
    if not l.strip():
        continue
    v = [float(x) for x in l.split()]
    x, y, z = v[0], v[1], v[2]
    # rotate 40 degrees about X, then shift by (0.1, 0.2, -0.15): the handle no longer along -Y
    y, z = c * y - s * z, s * y + c * z
    out.append(" ".join(str(t) for t in [x + 0.1, y + 0.2, z - 0.15] + v[3:]))
open(sys.argv[2], "w").write("\n".join(lines[:data]) + "\n" + "\n".join(out) + "\n")
PY
check "incorporate canonize of a moved cloud exits 0" \
    test "$(exit_code "$AF" incorporate canonize "$TMP/hook4_moved.pcd" --out "$TMP/hook4_c.pcd" --json)" = 0
cp "$TMP/out" "$TMP/canon.json"
"$AF" incorporate frame "$TMP/hook4.pcd" --json >"$TMP/frame.json"
check "incorporate canonize: the tooltip comes back within 5 mm" python3 -c "
import json, math
a = json.load(open('$TMP/canon.json'))['tooltip']; b = json.load(open('$TMP/frame.json'))['tooltip']
assert math.dist(a, b) < 0.005, (a, b)"
check "incorporate canonize: the handle's end from the shape" grep -q '"handle_side": "shape"' "$TMP/canon.json"
check "incorporate canonize of a missing file exits 1" \
    test "$(exit_code "$AF" incorporate canonize "$TMP/none.pcd" --out "$TMP/x.pcd")" = 1
check "incorporate canonize: a missing file is named" grep -q "none.pcd" "$TMP/err"
THESIS=../shared/data/thesis-tools
if [ -d "$THESIS/meshes" ]; then
  # The thesis's own mesh in its simulator's file frame: as loaded it lies flat in the hand;
  # canonized (auto) or held as the thesis held it (thesis), it drags the object.
  for frame in auto thesis; do
    check "sim drag of a thesis mesh ($frame) reaches the object" \
        test "$(exit_code "$AF" sim drag --tool "$THESIS/meshes/hok3.x" --phi 0 --theta 270 --frame $frame --json)" = 0
    check "sim drag of a thesis mesh ($frame) moves it" python3 -c "
import json; r = json.load(open('$TMP/out')); assert r['feasible'] and r['effect_m'] > 0.05, r"
  done
  check "incorporate canonize of a thesis mesh" \
      test "$(exit_code "$AF" incorporate canonize "$THESIS/meshes/rak2.x" --out "$TMP/rak2.obj")" = 0
  check "the canonized thesis mesh loads as canonical" \
      test "$(exit_code "$AF" sim drag --tool "$TMP/rak2.obj" --frame canonical --phi 0 --theta 270)" = 0
else
  echo "SKIP: the thesis's tool set is not at $THESIS (a fresh clone without ../shared)"
fi
check "sim pull" test "$(exit_code "$AF" sim pull --tool hook3 --phi 90 --alpha 2)" = 0
check "sim tools lists 50" test "$("$AF" sim tools | wc -l)" = 50
check "sim export" test "$(exit_code "$AF" sim export --tool hoe1 --out "$TMP/hoe1.obj")" = 0
check "sim render" test "$(exit_code "$AF" sim render --tool hoe1 --phi 90 --view 2 --out "$TMP/render")" = 0
check "sim render wrote a 16-bit depth PNG" test -s "$TMP/render/hoe1_view2_depth_mm.png"

# The gather graph writes byte-identical datasets with 1 and 2 threads (one trial per
# tool-pose and direction here, 1200 drags, to keep the test short).
"$AF" run graphs/experiments/gather_drag.yaml --set trials=1 --threads 1 --out "$TMP/gather1" --quiet
"$AF" run graphs/experiments/gather_drag.yaml --set trials=1 --threads 2 --out "$TMP/gather2" --quiet
check "gather wrote 1200 drags" test "$(($(wc -l <"$TMP/gather1/drag_trials.csv") - 1))" = 1200
check "gather: 1 and 2 threads give identical bytes" cmp -s "$TMP/gather1/drag_trials.csv" "$TMP/gather2/drag_trials.csv"

# The incorporation accuracy graph on two tools: reconstruction + pose estimation against the
# truth, accuracy.json with its documented keys, a table and one picture per tool-pose.
"$AF" run graphs/incorporation/accuracy.yaml --set 'tools=[rake2, shovel3]' --set 'phis=[0, 90]' \
    --out "$TMP/acc" --quiet
check "accuracy: 4 pictures" test "$(ls "$TMP/acc/pictures" | wc -l)" = 4
check "accuracy: table" grep -q '^| \*\*all\*\* | 4 |' "$TMP/acc/accuracy.md"
check "accuracy.json keys and pose success" python3 -c "
import json, sys
j = json.load(open('$TMP/acc/accuracy.json'))
ok = j['tool_poses'] == 4 and j['pose_success_pct'] == 100.0 and set(j['per_family']) == {'rake', 'shovel'}
ok = ok and all(k in j for k in ('reconstruction_nn_mm', 'tooltip_error_mm', 'phi_error_deg'))
ok = ok and j['tooltip_error_mm']['p90'] < 10 and j['phi_error_deg']['within_10deg_pct'] == 100.0
sys.exit(0 if ok else 1)"

# Tool recognition on a small known set: the graph's report and confusion matrices, and the
# CLI on a view cloud of a known tool and of one outside the set.
"$AF" run graphs/incorporation/recognize_tool.yaml --set 'known=[rake2, hoe3, stick4]' \
    --set 'tools=[rake2, hoe3, stick4, flat_top1]' --set grasps=2 --set training_views=12 \
    --out "$TMP/recog" --quiet
check "recognition: report and confusion matrices" test -s "$TMP/recog/recognition.md" -a \
    -s "$TMP/recog/confusion/families.csv" -a -s "$TMP/recog/confusion/rake.csv"
check "recognition.json: 6 known views, 2 unknown, flat_top unknown" python3 -c "
import json, sys
j = json.load(open('$TMP/recog/recognition.json'))
ok = j['known_tools'] == 3 and j['known']['cases'] == 6 and j['unknown']['cases'] == 2
ok = ok and j['known']['top1_pct'] >= 80 and j['unknown']['unknown_pct'] == 100.0
sys.exit(0 if ok else 1)"
cat >"$TMP/one_view.yaml" <<'EOF'
name: one_view
nodes:
  poses: {type: sim_tool_poses, params: {tools: [hoe3, flat_top1], phis: [30]}}
  camera: {type: sim_camera_views, params: {views: [0]}}
  cloud: {type: depth_to_hand_cloud}
  sink: {type: cloud_file_sink, params: {directory: views, prefix: view_}}
edges:
  - {from: poses.pose, to: camera.pose}
  - {from: camera.view, to: cloud.view}
  - {from: cloud.cloud, to: sink.cloud}
EOF
"$AF" run "$TMP/one_view.yaml" --out "$TMP/one_view" --quiet
views=("$TMP"/one_view/views/*)
check "one view per tool written" test "${#views[@]}" = 2
"$AF" incorporate recognize --known rake2 hoe3 stick4 --training-views 12 --view "${views[0]}" \
    --json >"$TMP/recog_hoe.json"
check "incorporate recognize: hoe3 recognised with its grasp" python3 -c "
import json, sys
j = json.load(open('$TMP/recog_hoe.json'))
sys.exit(0 if j['known'] and j['tool'] == 'hoe3' and abs(j['phi_deg'] - 30) < 15 else 1)"
"$AF" incorporate recognize --known rake2 hoe3 stick4 --training-views 12 --view "${views[1]}" \
    --json >"$TMP/recog_flat.json"
check "incorporate recognize: flat_top1 unknown, with the reason" python3 -c "
import json, sys
j = json.load(open('$TMP/recog_flat.json'))
sys.exit(0 if not j['known'] and j['reason'] else 1)"
check "incorporate recognize: a missing view file is an error" \
    test "$(exit_code "$AF" incorporate recognize --known rake2 --view "$TMP/none.pcd")" = 1
check "perceive_and_predict with an empty model: the parameter named" \
    test "$(exit_code "$AF" validate graphs/incorporation/perceive_and_predict.yaml --set model=)" = 1
check "... in the message" grep -q "node 'predict': parameter 'model' must not be empty" "$TMP/err" "$TMP/out"
mkdir -p "$TMP/empty_model"
check "perceive_and_predict with an empty model directory: an error naming model.json" \
    test "$(exit_code "$AF" run graphs/incorporation/perceive_and_predict.yaml --set model="$TMP/empty_model" \
      --set 'tools=[rake2]' --set 'phis=[0]' --set 'known=[rake2]' --set training_views=4 --quiet)" = 1
check "... in the message" grep -q "empty_model/model.json: missing" "$TMP/err"
echo "$pass passed, $fail failed"
test "$fail" = 0
