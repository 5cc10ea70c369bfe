#!/usr/bin/env bash
# `affordflow learn` end to end: exit codes, error messages, determinism of the JSON.
# Usage: learn_cli_test.sh path/to/affordflow   (run from the project root)
set -u
AF="$1"
DATA=tests/data/learning
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
fail=0

expect() {  # expect NAME RC PATTERN -- command...
  local name=$1 rc=$2 pattern=$3
  shift 4
  "$@" >"$TMP/out" 2>"$TMP/err"
  local got=$?
  if [ "$got" != "$rc" ]; then
    echo "FAIL $name: exit $got, expected $rc"; cat "$TMP/err"; fail=1; return
  fi
  if ! grep -qE -- "$pattern" "$TMP/out" "$TMP/err"; then
    echo "FAIL $name: output does not match /$pattern/"; cat "$TMP/out" "$TMP/err"; fail=1; return
  fi
  echo "ok   $name"
}

SMALL=(--dataset "$DATA/small" --features F --som 2x3 --epochs 10 --runs 2)
expect text 0 "^RAND +F " -- "$AF" learn "${SMALL[@]}"
expect json 0 '"pi_pct"' -- "$AF" learn "${SMALL[@]}" --json
expect missing-column 1 "missing column 'family'" -- \
  "$AF" learn --dataset "$DATA/missing_column.csv" --features F
expect nan-effect 1 "effect eff_2 is nan" -- "$AF" learn --dataset "$DATA/nan_effect.csv" --features F
expect one-tool 1 "only one tool \('rake0'\): 1OUT needs at least 2 tools" -- \
  "$AF" learn --dataset "$DATA/one_tool.csv" --features F --split 1OUT --som 1x2
expect too-few-samples 1 "fewer samples than SOM units" -- \
  "$AF" learn --dataset "$DATA/small" --features F
expect unknown-preset 1 "features 'BALAN' not in the dataset" -- \
  "$AF" learn --dataset "$DATA/small" --som 2x3
expect bad-split 2 "unknown split 'HALF'" -- "$AF" learn "${SMALL[@]}" --split HALF
expect no-dataset 2 "--dataset DIR is required" -- "$AF" learn
# The options are the learn_affordances node's parameters, with its checks and messages.
expect bad-range 2 "--executions: is 0, outside the allowed range" -- "$AF" learn "${SMALL[@]}" --executions 0
expect bad-method 2 "--method: is 'foo', not one of: som-grnn, multi-model" -- \
  "$AF" learn "${SMALL[@]}" --method foo
expect bad-int 2 "--folds: expected an integer, got 'x'" -- "$AF" learn "${SMALL[@]}" --folds x
expect bad-shape 2 "--som-rows: is 0, outside the allowed range" -- \
  "$AF" learn --dataset "$DATA/small" --features F --som-rows 0
expect bad-executor 2 "executor: unknown executor 'nope'" -- "$AF" learn "${SMALL[@]}" --executor nope

# Same seed, same bytes; any thread count.
"$AF" learn "${SMALL[@]}" --json --no-timing --threads 1 >"$TMP/a.json" || fail=1
"$AF" learn "${SMALL[@]}" --json --no-timing --threads 2 >"$TMP/b.json" || fail=1
if cmp -s "$TMP/a.json" "$TMP/b.json"; then echo "ok   deterministic"; else echo "FAIL deterministic"; fail=1; fi

# A synthetic dataset written by the CLI: features determine effects, PI well above 0.
"$AF" learn --write-synthetic "$TMP/syn" >/dev/null || fail=1
expect synthetic 0 "^RAND +BALAN +[0-9.]+ +[0-9.]+ +[3-9][0-9]\.[0-9] " -- \
  "$AF" learn --dataset "$TMP/syn" --som 6x8 --epochs 20 --runs 4 --split RAND

# Saved models and `affordflow predict`: the model's own layout only.
expect save-model 0 "saved the BALAN model \(trained on all 240 trials\)" -- \
  "$AF" learn --dataset "$TMP/syn" --som 6x8 --epochs 10 --runs 2 --split RAND \
  --no-action-selection --save-model "$TMP/models"
expect predict-table 0 "<- best" -- \
  "$AF" predict --model "$TMP/models/BALAN" --features "$TMP/syn/trials.csv"
# 24 unnamed columns (as `features omsegi` writes them): only --descriptor says what they are.
python3 -c 'import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
cols = [i for i, c in enumerate(rows[0]) if c.startswith("BALAN_")]
w = csv.writer(open(sys.argv[2], "w", newline=""))
w.writerow(["v%d" % i for i in range(len(cols))])
for r in rows[1:4]: w.writerow([r[i] for i in cols])' "$TMP/syn/trials.csv" "$TMP/plain.csv" || fail=1
expect predict-unnamed 1 "say which features they are with --descriptor" -- \
  "$AF" predict --model "$TMP/models/BALAN" --features "$TMP/plain.csv"
expect predict-wrong-preset 1 "the model reads BALAN feature vectors \(omsegi:BALAN, 24 values\), got omsegi:EGI" -- \
  "$AF" predict --model "$TMP/models/BALAN" --features "$TMP/plain.csv" --descriptor omsegi:EGI
expect predict-described 0 "<- best" -- \
  "$AF" predict --model "$TMP/models/BALAN" --features "$TMP/plain.csv" --descriptor omsegi:BALAN
expect predict-grasp 2 "takes no grasp" -- \
  "$AF" predict --model "$TMP/models/BALAN" --features "$TMP/syn/trials.csv" --phi 0 --delta 0
expect predict-no-model 1 "not a model directory" -- \
  "$AF" predict --model "$TMP/nothing" --features "$TMP/syn/trials.csv"
expect save-effect-categories 0 "" -- \
  "$AF" learn --dataset "$TMP/syn" --method effect-categories --features BALAN --split RAND \
  --runs 2 --save-model "$TMP/m2"
expect predict-effect-categories 0 "<- best" -- \
  "$AF" predict --model "$TMP/m2/BALAN" --features "$TMP/syn/trials.csv"
exit $fail
