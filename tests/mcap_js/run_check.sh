#!/usr/bin/env bash
# ctest entry of the @mcap/core cross-check: records record_views with affordflow (zstd), rewrites
# it with lz4 and without compression (bag recover), and reads all three with @mcap/core.
# Exit 77 (ctest SKIP) when Node.js is absent. Usage: run_check.sh PATH/TO/affordflow
set -u
AF="$1"
source "$(dirname "$0")/require_node.sh"
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
"$AF" run graphs/examples/record_views.yaml --out "$TMP/run" --quiet || exit 1
"$AF" bag recover "$TMP/run/views.mcap" "$TMP/views-lz4.mcap" --compression lz4 >/dev/null || exit 1
"$AF" bag recover "$TMP/run/views.mcap" "$TMP/views-none.mcap" --compression none >/dev/null || exit 1
cat >"$TMP/expected.json" <<JSON
{"profile": "ros2",
 "channels": {"/views/view": {"schema": "affordflow_msgs/msg/CameraView", "messages": 10},
              "/views/depth": {"schema": "sensor_msgs/msg/Image", "messages": 10}},
 "attachment": {"name": "graph.resolved.yaml", "file": "$TMP/run/graph.resolved.yaml"},
 "metadata": {"name": "affordflow",
              "keys": ["command_line", "software", "parameters", "seeds", "graph"]}}
JSON
status=0
for f in "$TMP/run/views.mcap" "$TMP/views-lz4.mcap" "$TMP/views-none.mcap"; do
  echo "== $(basename "$f")"
  (cd "$HERE" && node check.mjs "$f" "$TMP/expected.json") || status=1
done
exit $status
