#!/usr/bin/env bash
# graphs/scene/scene_map.yaml end to end on 10 scenes: every object found, none made up, the
# positions within a centimetre (median) of the simulator's truth, a .bt map written.
set -u
AF="$1"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
if ! "$AF" run graphs/scene/scene_map.yaml --set scenes=10 --out "$TMP/run" --quiet >"$TMP/log" 2>&1; then
  echo "FAIL: the graph did not run"; cat "$TMP/log"; exit 1
fi
python3 - "$TMP/run" <<'PY'
import json, os, sys
d = sys.argv[1]
j = json.load(open(d + "/scene_map.json"))
print(json.dumps(j))
bad = 0
def check(name, cond):
    global bad
    print(("ok   " if cond else "FAIL ") + name)
    bad += not cond
check("10 scenes", j["scenes"] == 10)
check("every object found", j["found"] == j["objects"] and j["objects"] >= 30)
check("no spurious object", j["spurious"] == 0)
check("median position error <= 10 mm", j["position_error_mm"]["median"] <= 10)
check("every zone seen", len(j["zones"]) == 5)
check("map.bt written", open(d + "/map.bt", "rb").read(28) == b"# Octomap OcTree binary file")
check("stdout/stderr quiet", os.path.getsize(d + "/../log") == 0)
sys.exit(1 if bad else 0)
PY
