#!/usr/bin/env bash
# The thesis's main experiment, as the README's first command runs it (perception in the loop:
# features of the estimated models, drags aimed with the estimated tooltip): the graph completes,
# writes the report, results.json and pictures; results.json meets the figures the experiment
# must reach, each beside its no-learning baseline: every preset's MAE below its baseline; BALAN
# and OCCUP above the thesis's best preset (RAND PI > 47 %, 1OUT PI > 36 %); EGI, whose
# normals-only histograms vary more between the trials of a tool-pose than between tool-poses on
# perceived models (docs/experiments.md), RAND PI > 25 %, 1OUT PI > 20 %; LOFO reported for every
# preset; action selection S > 81 %, G > 57 %. `affordflow learn` on an exported dataset
# reproduces every metric; a dataset without a column is a clear error. The run's model then
# drives perceive_and_predict and the table-cleaning demo.
#
# With AFFORDFLOW_TEST_SMALL=1 (the sanitizer builds) every part runs at a small size (1 trial per
# tool-pose and direction, short learning, few episodes) and checks what does not depend on the
# size: the files, their structure, finite metrics, determinism, the same bytes over DDS; the
# figures' limits are checked by the full-size run of the release build.
#
# Usage: main_experiment_test.sh path/to/affordflow WORK PART   (run from the project root)
# PART: main (the experiment's run, into WORK/run, kept for the parts after it), architectures
# (the thesis's first two architectures), models (the experiment on other models, and `learn`
# reproducing it), perceive and table_cleaning (both use WORK/run's BALAN model), or all (each
# in turn). CTest runs the parts as separate tests, so that they share the cores with the rest.
set -u
AF="$1"
WORK="$2"
PART="$3"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fail=1; }
RUN="$WORK/run"
SMALL=${AFFORDFLOW_TEST_SMALL:-0}
if [ "$SMALL" = 1 ]; then
  echo "small sizes (AFFORDFLOW_TEST_SMALL=1): the figures' limits are the release run's"
  # One grasp (phi 0) of each tool: 50 tool-poses, so a 5 x 6 lattice (the full run's 15 x 20
  # needs more samples than units).
  TRIALS=1; POSES=50; SOM_SET=(--set 'poses.phis=[0]' --set learn.som_rows=5 --set learn.som_cols=6)
  MAIN_SET=(--set trials=1 --set runs=2 --set epochs=5 --set samples=4 "${SOM_SET[@]}")
else
  TRIALS=4; POSES=150; SOM_SET=(); MAIN_SET=()
fi
DRAGS=$((TRIALS * POSES * 8))  # 8 directions per trial

other() {  # other NAME[:LABEL] RESULTS... -- run options
  local name=${1%%:*} label=${1#*:}; shift
  local files=()
  while [ "$1" != "--" ]; do files+=("$1"); shift; done
  shift
  if ! "$AF" run "graphs/experiments/$name.yaml" --out "$TMP/$label" --quiet "$@" >"$TMP/log" 2>&1; then
    bad "$label runs"; cat "$TMP/log"; return
  fi
  for f in "${files[@]}"; do
    if python3 - "$TMP/$label/$f" "$SMALL" <<'PY'; then ok "$label $f: PI > 0 (small: finite)"; else bad "$label $f"; fi
import json, math, sys
r = json.load(open(sys.argv[1]))
# LOFO (a family never seen) is reported, not required to beat its baseline.
pis = [m["pi_pct"] for name, split in r["splits"].items() if name != "LOFO" for m in split.values()]
print("  PI", pis)
small = sys.argv[2] == "1"
sys.exit(0 if pis and all(math.isfinite(p) if small else p > 0 for p in pis) else 1)
PY
  done
}

part_main() {
rm -rf "$RUN"
mkdir -p "$WORK"
if "$AF" run graphs/experiments/drag_affordances.yaml --out "$RUN" --quiet "${MAIN_SET[@]}" >"$TMP/log" 2>&1; then
  ok "graph runs"
else
  bad "graph runs"; cat "$TMP/log"; exit 1
fi
for f in report.md results.json affordance_vectors.png som_tool_pose.png som_affordance.png \
    umatrix.png drag_trials.csv dataset/trials.csv dataset/augmented.csv dataset/dataset.json \
    models/BALAN/model.json models/EGI/model.json models/OCCUP/model.json; do
  if [ -s "$RUN/$f" ]; then ok "writes $f"; else bad "writes $f"; fi
done
for pattern in '^\| RAND \| BALAN \|' '^\| 1OUT \| OCCUP \|' '^\| \*\*total\*\* \|' \
    'affordance_vectors.png' 'thesis PI'; do
  if grep -qE "$pattern" "$RUN/report.md"; then ok "report has /$pattern/"; else
    bad "report has /$pattern/"; fi
done

python3 - "$RUN/results.json" "$SMALL" <<'PY' || fail=1
import json, math, sys
r = json.load(open(sys.argv[1]))
small = sys.argv[2] == "1"
bad = 0
def check(name, value, limit, beside):
    global bad
    ok = math.isfinite(value) if small else value > limit
    if small: limit = "finite; the limit " + str(limit) + " is the full run's"
    print(("ok  " if ok else "FAIL") + f" {name} = {value:.1f} (> {limit}; {beside})")
    bad += not ok
limits = {("RAND", "BALAN"): 47.0, ("RAND", "OCCUP"): 47.0, ("RAND", "EGI"): 25.0,
          ("1OUT", "BALAN"): 36.0, ("1OUT", "OCCUP"): 36.0, ("1OUT", "EGI"): 20.0}
for (split, preset), limit in limits.items():
    m = r["splits"][split][preset]
    check(f"{split} {preset} PI %", m["pi_pct"], limit,
          f"MAE {m['mae_cm']:.2f} cm, no learning {m['mae_bl_cm']:.2f} cm")
    if not small and not (m["mae_cm"] < m["mae_bl_cm"]):
        print(f"FAIL {split} {preset}: MAE {m['mae_cm']} not below its baseline {m['mae_bl_cm']}")
        bad += 1
for preset in ("BALAN", "EGI", "OCCUP"):
    m = r["splits"].get("LOFO", {}).get(preset)
    if not m or m["runs"] != 5:
        print(f"FAIL LOFO {preset}: not reported over the 5 families: {m}"); bad += 1
    else:
        print(f"ok   LOFO {preset} PI % = {m['pi_pct']:.1f} (reported; MAE {m['mae_cm']:.2f} cm, "
              f"no learning {m['mae_bl_cm']:.2f} cm)")
a = r["action_selection"]
if a["executor"] != "sim":
    print("FAIL action selection did not execute in the simulator:", a["executor"]); bad += 1
check("S %", a["S_pct"], 81.0, f"no learning {a['S_bl_pct']:.1f}")
check("G %", a["G_pct"], 57.0, f"no learning {a['G_bl_pct']:.1f}")
if set(a["per_family"]) != {"hoe", "hook", "rake", "shovel", "stick"}:
    print("FAIL per_family:", sorted(a["per_family"])); bad += 1
sys.exit(1 if bad else 0)
PY

# Every drag's effect is seen by the head camera too, close to the simulator's truth, and the
# dataset learns from the seen one.
if python3 - "$RUN/drag_trials.csv" "$RUN/dataset/trials.csv" "$DRAGS" <<'PY'; then ok "effects seen by the head camera"; else bad "effects seen by the head camera"; fi
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == int(sys.argv[3]), len(rows)
assert all(r["object_seen"] == "1" for r in rows), "a cube out of view"
err = [float(r["effect_error_mm"]) for r in rows if r["feasible"] == "1"]
print(f"  effect error median {statistics.median(err):.2f} mm, max {max(err):.2f} mm")
assert statistics.median(err) < 2 and max(err) < 10, (statistics.median(err), max(err))
seen = sorted(round(float(r["seen_effect_m"]), 9) for r in rows)
ds = list(csv.DictReader(open(sys.argv[2])))
learned = sorted(round(float(r[f"eff_{k}"]), 9) for r in ds for k in range(8))
assert seen == learned, "the dataset's effects are not the seen ones"
PY

# The saved model predicts every trial of the dataset it was trained on.
if "$AF" predict --model "$RUN/models/BALAN" --features "$RUN/dataset/trials.csv" --json \
    >"$TMP/pred.json" 2>"$TMP/err" &&
  python3 - "$TMP/pred.json" "$DRAGS" <<'PY'; then ok "predict with the run's BALAN model"; else bad "predict with the run's BALAN model"; cat "$TMP/err"; fi
import json, math, sys
p = json.load(open(sys.argv[1]))
rows = p["predictions"]
assert len(rows) == int(sys.argv[2]) // 8, len(rows)
assert all(len(r["effects"]) == 8 and all(math.isfinite(e) for e in r["effects"]) for r in rows)
assert p["effect_unit"] == "m" and p["action_unit"] == "deg"
PY

# A dataset with a missing column is a clear error naming it.
mkdir -p "$TMP/broken"
cut -d, -f2- "$RUN/dataset/trials.csv" >"$TMP/broken/trials.csv"
if "$AF" learn --dataset "$TMP/broken" --features BALAN >"$TMP/out" 2>&1; then
  bad "missing column rejected"
elif grep -q "missing column 'tool'" "$TMP/out"; then ok "missing column rejected"; else
  bad "missing column message"; cat "$TMP/out"; fi
}

part_architectures() {
# The graphs of the thesis's first two architectures run too (smaller settings), and their
# models beat their no-learning baselines.
if [ "$SMALL" = 1 ]; then
  other pull_effect_categories results.json -- --set trials=1 --set runs=1
  other multi_model results_oriented.json results_canonical.json -- --set runs=1 \
    --set learn_oriented.tool_runs=1 --set learn_canonical.tool_runs=1
else
  other pull_effect_categories results.json -- --set trials=3 --set runs=4
  other multi_model results_oriented.json results_canonical.json -- --set runs=4 \
    --set learn_oriented.tool_runs=5 --set learn_canonical.tool_runs=5
fi
}

part_models() {
# The main experiment on other models, with smaller settings (3 trials instead of 4: 3600 drags;
# 2 runs of 20 epochs): the simulator's own, and the reconstruction from five views. Each aims
# its drags with its own tooltip: the true one (aim error 0), or the perceived one (errors of
# millimetres, so other effects).
if [ "$SMALL" = 1 ]; then M_TRIALS=1 M_RUNS=1 M_EPOCHS=5 M_SOM=5x6; else
  M_TRIALS=3 M_RUNS=2 M_EPOCHS=20 M_SOM=15x20; fi
for m in truth reconstructed; do
  other "drag_affordances:models_$m" results.json -- --set models=$m --set runs=$M_RUNS \
    --set epochs=$M_EPOCHS --set trials=$M_TRIALS "${SOM_SET[@]}"
  if python3 - "$TMP/models_$m/drag_trials.csv" "$m" "$((M_TRIALS * POSES * 8))" <<'PY'; then ok "models=$m: drags aimed with its tooltip"; else bad "models=$m: aim errors"; fi
import csv, statistics, sys
rows = list(csv.DictReader(open(sys.argv[1])))
err = [float(r["aim_error_mm"]) for r in rows]
assert len(rows) == int(sys.argv[3]), len(rows)
if sys.argv[2] == "truth":
    assert max(err) == 0, max(err)
else:
    med = statistics.median(err)
    print(f"  median aim error {med:.1f} mm")
    assert 0 < med < 15, med
PY
done

# An exported dataset reproduces every metric through the CLI (same settings as the graph that
# exported it: the models=truth run above, whose learning is short).
TR="$TMP/models_truth"
if "$AF" learn --dataset "$TR/dataset" --features BALAN,EGI,OCCUP --split RAND,1OUT,LOFO \
    --runs $M_RUNS --epochs $M_EPOCHS --som $M_SOM --executor sim --json --no-timing --save-model "$TMP/models" \
    >"$TMP/cli.json" 2>"$TMP/err"; then
  if diff -r "$TR/models" "$TMP/models" >/dev/null; then ok "learn --save-model writes the graph's models"; else
    bad "learn --save-model writes the graph's models"; diff -r "$TR/models" "$TMP/models" | head; fi
  if python3 - "$TR/results.json" "$TMP/cli.json" <<'PY'; then ok "learn reproduces the experiment"; else bad "learn reproduces the experiment"; fi
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
a.pop("timing_s", None); b.pop("timing_s", None)
if a != b:
    for k in a:
        if a.get(k) != b.get(k): print("differs:", k)
    sys.exit(1)
PY
else
  bad "learn on the exported dataset"; cat "$TMP/err"
fi
}

part_perceive() {
# From views to the action the robot would choose, with the run's saved BALAN model (trained on
# perceived models): 5 tools x 3 grasps recognised among the 50 (or reconstructed), their
# predicted best drags executed, each prediction the mean over 16 turned copies of the model.
# Both the perceived chain, the robot's own loop, and the same model fed the simulator's exact
# models must reach 90 % of the truly best effect (98.3 and 98.5 % when written;
# docs/incorporation.md has both over all 150 tool-poses).
PP="$TMP/perceive"
if [ "$SMALL" = 1 ]; then PP_TOOLS='tools=[hook5]' PP_N=3; else
  PP_TOOLS='tools=[rake2, hoe3, hook5, shovel1, stick4]' PP_N=15; fi
if "$AF" run graphs/incorporation/perceive_and_predict.yaml --set model="$RUN/models/BALAN" \
    --set "$PP_TOOLS" --out "$PP" --quiet >"$TMP/log" 2>&1; then
  ok "perceive_and_predict runs"
else
  bad "perceive_and_predict runs"; cat "$TMP/log"
fi
if [ "$(ls "$PP/pictures" 2>/dev/null | wc -l)" = $PP_N ]; then ok "perceive_and_predict: $PP_N pictures"; else
  bad "perceive_and_predict: $PP_N pictures"; fi
python3 - "$PP" "$PP_N" "$SMALL" <<'PY' || fail=1
import csv, json, sys
d = sys.argv[1]
n = int(sys.argv[2])
small = sys.argv[3] == "1"
j = json.load(open(d + "/prediction.json"))
rows = list(csv.DictReader(open(d + "/predictions.csv")))
bad = 0
def check(name, cond):
    global bad
    print(("ok   " if cond else "FAIL ") + name)
    bad += not cond
check(f"predictions.csv: {n} tool-poses", len(rows) == n)
check("every tool-pose recognised or reconstructed",
      all(r["source"] in ("recognised", "reconstructed") for r in rows))
t, p = j["true_model"], j["perceived"]
print(f"  effect of the truly best: true model {t['effect_of_best_pct']:.1f} %, perceived "
      f"{p['effect_of_best_pct']:.1f} %")
if small:
    check("effects of the best finite (the 90 % limits are the full run's)",
          0 <= p["effect_of_best_pct"] <= 100.0001 and 0 <= t["effect_of_best_pct"] <= 100.0001)
else:
    check("perceived chain reaches >= 90 % of the best effect", p["effect_of_best_pct"] >= 90)
    check("true-model chain reaches >= 90 % of the best effect", t["effect_of_best_pct"] >= 90)
check("perceived chain over every tool-pose", p["tool_poses"] == n and p["predicted"] == n)
sys.exit(1 if bad else 0)
PY
}

part_table_cleaning() {
# The table-cleaning behaviour (thesis ch. 7) with the run's BALAN model, on the first 25 of the
# graph's 50 seeded scenes, for time (docs/table_cleaning.md has the 50): selection clears >= 95 %
# of the objects a hand or tool reaches, within 1.25 x the oracle's actions per object, with
# >= 30 % fewer tool requests than handover (25 scenes, seed 1, when written: 98.8 %, 1.09 x,
# 32.7 % fewer). random_action, reported by the graph's default run, is left out here for time;
# the small runs below include it.
TC="$TMP/table_cleaning"
# TC_PIC: an episode whose pictures the graph writes (it draws the first few of each policy).
if [ "$SMALL" = 1 ]; then TC_N=2 TC_SMALL_N=1 TC_PIC=1; else TC_N=25 TC_SMALL_N=4 TC_PIC=2; fi
if "$AF" run graphs/demo/table_cleaning.yaml --set model="$RUN/models/BALAN" --out "$TC" \
    --set episodes=$TC_N --set 'policies=[selection, handover, oracle]' --quiet >"$TMP/log" 2>&1; then
  ok "table_cleaning runs"
else
  bad "table_cleaning runs"; cat "$TMP/log"
fi
for f in results.json report.md timings.json steps.csv pictures/selection_episode0.png \
    "pictures/oracle_episode$TC_PIC.png"; do
  if [ -s "$TC/$f" ]; then ok "table_cleaning writes $f"; else bad "table_cleaning writes $f"; fi
done
python3 - "$TC/results.json" "$TC_N" "$SMALL" <<'PY' || fail=1
import json, sys
r = json.load(open(sys.argv[1]))
n = int(sys.argv[2])
small = sys.argv[3] == "1"
bad = 0
def check(name, cond):
    global bad
    print(("ok   " if cond else "FAIL ") + name)
    bad += not cond
keys = {"cleared_pct", "reachable_cleared_pct", "actions_per_object", "tool_requests_per_episode",
        "help_requests", "failed_actions"}
check(f"results.json: {n} episodes and their objects", r["episodes"] == n and r["objects"] >= n)
for p in ("selection", "handover", "oracle"):
    check(f"results.json: {p} with every figure", keys <= set(r["policies"][p]))
s, h, o = r["policies"]["selection"], r["policies"]["handover"], r["policies"]["oracle"]
print(f"  selection: reachable cleared {s['reachable_cleared_pct']} %, actions/object "
      f"{s['actions_per_object']} (oracle {o['actions_per_object']}), tool requests/episode "
      f"{s['tool_requests_per_episode']} (handover {h['tool_requests_per_episode']})")
if small:
    print("  (small: the limits on these figures are the full run's)")
else:
    check("selection clears >= 95 % of the reachable objects", s["reachable_cleared_pct"] >= 95)
    check("selection's actions per object within 1.25 x the oracle's",
          s["actions_per_object"] <= 1.25 * o["actions_per_object"])
    check("selection asks for >= 30 % fewer tools than handover",
          s["tool_requests_per_episode"] <= 0.7 * h["tool_requests_per_episode"])
check("the scene map's median position error <= 1 cm",
      all(v["map_position_error_median_mm"] <= 10 for v in r["policies"].values()))
sys.exit(1 if bad else 0)
PY
# The same seed gives the same results.json on 1 and 2 threads; tables without objects, and
# objects nothing reaches, end with no action and an outcome per object. The oracle, half the
# time of these runs, is left out of them: its episodes are checked above.
FEW='policies=[selection, handover, random_action]'
for t in 1 2; do
  "$AF" run graphs/demo/table_cleaning.yaml --set model="$RUN/models/BALAN" --set episodes=$TC_SMALL_N --set "$FEW" \
      --threads $t --out "$TMP/tc_threads$t" --quiet >"$TMP/log" 2>&1 || { bad "table_cleaning --threads $t"; cat "$TMP/log"; }
done
if cmp -s "$TMP/tc_threads1/results.json" "$TMP/tc_threads2/results.json" &&
   cmp -s "$TMP/tc_threads1/steps.csv" "$TMP/tc_threads2/steps.csv"; then
  ok "table_cleaning: the same bytes on 1 and 2 threads"
else
  bad "table_cleaning: the same bytes on 1 and 2 threads"
fi
# ... and with every push and drag executed by two simulator servers over DDS (domain 73).
"$AF" sim serve --workers 2 --domain 73 >"$TMP/serve.log" 2>&1 &
SERVE=$!
AFFORDFLOW_DDS_DOMAIN=73 "$AF" run graphs/demo/table_cleaning.yaml --set model="$RUN/models/BALAN" \
    --set episodes=$TC_SMALL_N --set "$FEW" --set executor=dds --out "$TMP/tc_dds" --quiet >"$TMP/log" 2>&1 || cat "$TMP/log"
kill -INT $SERVE; wait $SERVE
if cmp -s "$TMP/tc_threads2/results.json" "$TMP/tc_dds/results.json" &&
   cmp -s "$TMP/tc_threads2/steps.csv" "$TMP/tc_dds/steps.csv" &&
   [ "$(grep -c 'served (0 errors)' "$TMP/serve.log")" = 2 ]; then
  ok "table_cleaning: the same bytes with 2 simulator servers over DDS ($(grep -o '[0-9]* served' "$TMP/serve.log" | tr '\n' ' '))"
else
  bad "table_cleaning: the same bytes with 2 simulator servers over DDS"; cat "$TMP/serve.log"
fi
"$AF" run graphs/demo/table_cleaning.yaml --set model="$RUN/models/BALAN" --set episodes=2 \
    --set min_objects=0 --set max_objects=0 --out "$TMP/tc_empty" --quiet >"$TMP/log" 2>&1 || cat "$TMP/log"
"$AF" run graphs/demo/table_cleaning.yaml --set model="$RUN/models/BALAN" --set episodes=2 \
    --set 'scene=[0, -0.72, 0.0, 0, 0.05, 0.05, 0.05, 2, -0.30, 0.36, 0, 0.05, 0.05, 0.06]' \
    --out "$TMP/tc_far" --quiet >"$TMP/log" 2>&1 || cat "$TMP/log"
python3 - "$TMP/tc_empty/results.json" "$TMP/tc_far/results.json" <<'PY' || fail=1
import json, sys
e, f = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
ok = (e["objects"] == 0 and all(p["actions_per_object"] == 0 and p["help_requests"] == 0
                                for p in e["policies"].values()))
print(("ok   " if ok else "FAIL ") + "table_cleaning: an empty table ends with nothing done")
ok2 = (f["objects"] == 4 and all(p["help_requests"] == 4 and p["actions"] == 0 and
                                 p["outcomes"] == {"help": 4} for p in f["policies"].values()))
print(("ok   " if ok2 else "FAIL ") + "table_cleaning: objects out of range get help, no action")
sys.exit(0 if ok and ok2 else 1)
PY

# The scene streamed as it runs (table_cleaning_live.yaml): a plain ROS 2 subscriber, built only
# from ROS 2's own MarkerArray definitions, receives the first episode's arrays on domain 71, and
# the same arrays are recorded into table_scene.mcap.
SUB="$(dirname "$AF")/ros2_marker_subscriber"
if [ -x "$SUB" ]; then
  TL="$TMP/tc_live"
  "$SUB" 71 rt/affordflow/table_scene 4 120 >"$TMP/sub.log" 2>&1 &
  SP=$!
  AFFORDFLOW_DDS_DOMAIN=71 "$AF" run graphs/demo/table_cleaning_live.yaml \
      --set model="$RUN/models/BALAN" --set episodes=1 --set 'policies=[selection]' \
      --set stream_episodes=1 --set subscribers=1 --out "$TL" --quiet >"$TMP/log" 2>&1 || cat "$TMP/log"
  wait $SP; SR=$?
  if [ $SR = 0 ] && grep -q "^type visualization_msgs::msg::dds_::MarkerArray_" "$TMP/sub.log" &&
     grep -q "^array 1 .*frame=robot .*delete_all=1 objects=[1-9].*text=\[selection, episode 0\]" "$TMP/sub.log" &&
     grep -q "^array 4 .*text=\[selection, episode 0, step" "$TMP/sub.log"; then
    ok "table_cleaning_live: a ROS 2 subscriber receives the scene as MarkerArray"
  else
    bad "table_cleaning_live: a ROS 2 subscriber receives the scene as MarkerArray"; cat "$TMP/sub.log" "$TMP/log"
  fi
  steps=$(python3 -c "import csv,sys; print(sum(1 for r in csv.DictReader(open(sys.argv[1]))))" "$TL/steps.csv")
  if "$AF" bag info "$TL/table_scene.mcap" | grep -qE "/affordflow/table_scene +visualization_msgs/msg/MarkerArray \[cdr\] +$((steps + 1)) msgs" &&
     "$AF" bag verify "$TL/table_scene.mcap" >/dev/null 2>&1; then
    ok "table_cleaning_live: table_scene.mcap holds the episode's $((steps + 1)) arrays"
  else
    bad "table_cleaning_live: table_scene.mcap holds the episode's arrays"; "$AF" bag info "$TL/table_scene.mcap"
  fi
else
  bad "ros2_marker_subscriber is built next to affordflow"
fi
}

needs_model() {
  if [ ! -s "$RUN/models/BALAN/model.json" ]; then
    bad "the main run's model $RUN/models/BALAN (part main runs first)"; exit 1
  fi
}
case "$PART" in
  main) part_main ;;
  architectures) part_architectures ;;
  models) part_models ;;
  perceive) needs_model; part_perceive ;;
  table_cleaning) needs_model; part_table_cleaning ;;
  all) part_main; part_architectures; part_models; part_perceive; part_table_cleaning ;;
  *) echo "unknown part '$PART'"; exit 2 ;;
esac
exit $fail
