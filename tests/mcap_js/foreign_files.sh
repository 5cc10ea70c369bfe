#!/usr/bin/env bash
# MCAP files written by the reference TypeScript writer (@mcap/core) in the layouts other tools
# choose (write_variants.mjs: no statistics, channels and schemas not repeated in the summary, no
# attachment or metadata index, unchunked, no summary section at all, no indexes): `bag info`
# reports every message, channel, schema, attachment and metadata record of each, and `bag verify`
# accepts each. Exit 77 (ctest SKIP) when Node.js is absent. Usage: foreign_files.sh AFFORDFLOW
set -u
AF="$1"
source "$(dirname "$0")/require_node.sh"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
(cd "$HERE" && node write_variants.mjs "$TMP") >"$TMP/files" || { echo "FAIL: write_variants.mjs"; exit 1; }
status=0
while read -r f; do
  if ! "$AF" bag info "$TMP/$f" --json >"$TMP/$f.json" 2>"$TMP/err"; then
    echo "FAIL: bag info $f: $(cat "$TMP/err")"; status=1; continue
  fi
  python3 - "$f" "$TMP/$f.json" <<'PY' || status=1
import json, sys
name, path = sys.argv[1], sys.argv[2]
j = json.load(open(path))
got = {
    "messages": j["messages"],
    "channels": sorted((c["topic"], c["schema"], c["messages"]) for c in j["channels"]),
    "schemas": sorted(s["name"] for s in j["schemas"]),
    "attachments": sorted(a["name"] for a in j["attachments"]),
    "metadata": [m["name"] for m in j["metadata"]],
    "profile": j["profile"],
    "time": (j["start_time_ns"], j["end_time_ns"]),
    "warnings": j["warnings"],
}
want = {
    "messages": 25,
    "channels": [("/chatter", "std_msgs/msg/String", 9), ("/point", "geometry_msgs/msg/Point", 8),
                 ("/raw", "", 8)],
    "schemas": ["geometry_msgs/msg/Point", "std_msgs/msg/String"],
    "attachments": ["a.txt", "b.txt"],
    "metadata": ["tool"],
    "profile": "ros2",
    "time": (1000, 1240),
    "warnings": [],
}
bad = [k for k in want if got[k] != want[k]]
for k in bad:
    print(f"FAIL: {name}: {k} is {got[k]!r}, expected {want[k]!r}")
if not bad:
    print(f"ok: {name}: bag info ({j['summary']})")
sys.exit(1 if bad else 0)
PY
  if "$AF" bag verify "$TMP/$f" >"$TMP/out" 2>"$TMP/err"; then
    echo "ok: $f: bag verify"
  else
    echo "FAIL: bag verify $f: $(cat "$TMP/err")"; status=1
  fi
done <"$TMP/files"
[ "$(wc -l <"$TMP/files")" -ge 7 ] || { echo "FAIL: fewer than 7 files written"; status=1; }
exit $status
