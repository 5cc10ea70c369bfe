#!/usr/bin/env bash
# Recording and replay end to end: replay determinism against the live run, bag info,
# recovery of a recorder killed with SIGKILL, a full disk (a 4 MiB tmpfs, when root).
# Usage: mcap_cli_test.sh PATH/TO/affordflow   (run from the project root)
set -u
AF="$1"
TMP=$(mktemp -d)
cleanup() {
  if mountpoint -q "$TMP/small" 2>/dev/null; then umount "$TMP/small"; fi
  rm -rf "$TMP"
}
trap cleanup EXIT
pass=0
fail=0
check() {  # check NAME COMMAND...: passes when the command succeeds
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $name"; fi
}
exit_code() { "$@" >"$TMP/out" 2>"$TMP/err"; echo $?; }

# --- live run, two replays ------------------------------------------------------------------
code=$(exit_code "$AF" run graphs/examples/record_views.yaml --out "$TMP/live" --threads 2 --quiet)
check "record_views runs (got $code: $(tail -n 2 "$TMP/err"))" test "$code" = 0
REC="$TMP/live/views.mcap"
check "record_views wrote views.mcap" test -s "$REC"
for i in 1 2; do
  code=$(exit_code "$AF" replay "$REC" graphs/examples/replay_views.yaml --fast --out "$TMP/replay$i" --quiet)
  check "replay $i exits 0 (got $code: $(tail -n 2 "$TMP/err"))" test "$code" = 0
done
check "replay wrote features" test -s "$TMP/replay1/features.csv"
check "the features have one row per view (10 + header)" test "$(wc -l <"$TMP/replay1/features.csv")" = 11
check "replay 1 = replay 2 (bytes)" cmp -s "$TMP/replay1/features.csv" "$TMP/replay2/features.csv"
check "replay = live run (bytes)" cmp -s "$TMP/live/features.csv" "$TMP/replay1/features.csv"
check "replayed clouds identical" diff -r -q "$TMP/replay1/clouds" "$TMP/replay2/clouds"
# --rate keeps the recorded timing (here nanoseconds apart); the outputs are the same.
code=$(exit_code "$AF" replay "$REC" graphs/examples/replay_views.yaml --rate 2 --out "$TMP/replay-rate" --quiet)
check "replay --rate exits 0 (got $code: $(tail -n 2 "$TMP/err"))" test "$code" = 0
check "replay --rate = live run (bytes)" cmp -s "$TMP/live/features.csv" "$TMP/replay-rate/features.csv"
# --map: the same features from a graph without a source node.
cat >"$TMP/plain.yaml" <<'YAML'
name: plain_views
nodes:
  to_cloud: {type: depth_to_hand_cloud}
  omsegi: {type: omsegi, params: {preset: BALAN}}
  rows: {type: feature_to_record}
  table: {type: csv_sink, params: {path: features.csv}}
edges:
  - {from: to_cloud.cloud, to: omsegi.cloud}
  - {from: omsegi.features, to: rows.features}
  - {from: rows.record, to: table.record}
YAML
code=$(exit_code "$AF" replay "$REC" "$TMP/plain.yaml" --map /views/view=to_cloud.view --out "$TMP/mapped" --quiet)
check "replay --map exits 0 (got $code: $(tail -n 2 "$TMP/err"))" test "$code" = 0
check "replay --map = live run (bytes)" cmp -s "$TMP/live/features.csv" "$TMP/mapped/features.csv"
code=$(exit_code "$AF" replay "$REC" "$TMP/plain.yaml" --map /views/nope=to_cloud.view)
check "--map of a missing channel exits 1" test "$code" = 1
check "--map of a missing channel names the channels" grep -q "has no channel '/views/nope' (channels: /views/view, /views/depth)" "$TMP/err"
code=$(exit_code "$AF" replay "$REC" "$TMP/plain.yaml" --map /views/depth=to_cloud.view)
check "--map of a channel of another type exits 1" test "$code" = 1
check "--map type mismatch names the ports" grep -q "carries Image but g/to_cloud.view takes CameraView" "$TMP/err"
code=$(exit_code "$AF" replay "$REC" "$TMP/plain.yaml")
check "replay of a graph without source or --map exits 1" test "$code" = 1
check "replay of a graph without source or --map hints at --map" grep -q "hint: without an mcap_source node" "$TMP/err"

# --- bag info --------------------------------------------------------------------------------
code=$(exit_code "$AF" bag info "$REC" --json)
check "bag info --json exits 0" test "$code" = 0
cp "$TMP/out" "$TMP/info.json"
check "info: profile ros2" grep -q '"profile": "ros2"' "$TMP/info.json"
check "info: 20 messages" grep -q '"messages": 20,' "$TMP/info.json"
check "info: CameraView schema" grep -q '"name": "affordflow_msgs/msg/CameraView"' "$TMP/info.json"
check "info: Image channel" grep -q '"schema": "sensor_msgs/msg/Image"' "$TMP/info.json"
check "info: graph attachment" grep -q '"name": "graph.resolved.yaml"' "$TMP/info.json"
check "info: command line" grep -q '"command_line": ".*affordflow run graphs/examples/record_views.yaml' "$TMP/info.json"
check "info: seeds" grep -q '"seeds": "poses.seed=1; camera.seed=1"' "$TMP/info.json"
check "info: parameters" grep -q '"parameters": "tools=\[rake2, hook5\]; seed=1; recording=views.mcap"' "$TMP/info.json"
check "info: version" grep -q '"software": "affordflow ' "$TMP/info.json"
check "info: offered QoS" grep -q 'offered_qos_profiles' "$TMP/info.json"
code=$(exit_code "$AF" bag info "$REC")
check "bag info (text) lists the channels" grep -q "/views/view  affordflow_msgs/msg/CameraView \[cdr\]  10 msgs" "$TMP/out"
check "bag verify ok" test "$(exit_code "$AF" bag verify "$REC")" = 0
code=$(exit_code "$AF" bag info "$TMP/plain.yaml")
check "bag info of a non-MCAP file exits 1" test "$code" = 1
check "bag info of a non-MCAP file says so" grep -q "not an MCAP file (bad magic)" "$TMP/err"

# A flipped byte in a chunk: verify names the file, the offset and the record.
python3 - "$REC" "$TMP/flipped.mcap" <<'PY'
import sys
data = bytearray(open(sys.argv[1], "rb").read())
data[len(data) // 3] ^= 0x10
open(sys.argv[2], "wb").write(data)
PY
code=$(exit_code "$AF" bag verify "$TMP/flipped.mcap")
check "verify of a flipped byte exits 1" test "$code" = 1
check "verify reports the chunk, offset and cause" grep -qE "flipped.mcap: offset [0-9]+: Chunk: (uncompressed CRC mismatch|zstd: )" "$TMP/err"
code=$(exit_code "$AF" replay "$TMP/flipped.mcap" graphs/examples/replay_views.yaml --out "$TMP/replay-bad" --quiet)
check "replay of a damaged file fails (got $code)" test "$code" = 1

# --- a recorder killed with SIGKILL ------------------------------------------------------------
cat >"$TMP/endless.yaml" <<'YAML'
name: endless
nodes:
  tick: {type: counter, params: {count: 0, period_s: 0.002, realtime: true}}
  record: {type: mcap_record, params: {path: ticks.mcap, topics: [/ticks], chunk_kib: 1}}
edges:
  - {from: tick.record, to: record.in0}
YAML
"$AF" run "$TMP/endless.yaml" --out "$TMP/killed" --quiet >/dev/null 2>&1 &
pid=$!
sleep 2
kill -9 "$pid"
wait "$pid" 2>/dev/null
check "the killed recorder left a file" test -s "$TMP/killed/ticks.mcap"
code=$(exit_code "$AF" bag info "$TMP/killed/ticks.mcap")
check "bag info reads a killed file (got $code)" test "$code" = 0
check "bag info says it is truncated" grep -q "truncated" "$TMP/out"
code=$(exit_code "$AF" bag recover "$TMP/killed/ticks.mcap" "$TMP/recovered.mcap")
check "bag recover exits 0 (got $code: $(cat "$TMP/err"))" test "$code" = 0
n=$(sed -n 's/.*: \([0-9]*\) messages from \([0-9]*\) complete chunk.*/\1/p' "$TMP/out")
chunks=$(sed -n 's/.*messages from \([0-9]*\) complete chunk.*/\1/p' "$TMP/out")
check "recovered messages from several chunks ($n from $chunks)" test "${n:-0}" -gt 50 -a "${chunks:-0}" -gt 5
check "the recovered file verifies" test "$(exit_code "$AF" bag verify "$TMP/recovered.mcap")" = 0
"$AF" bag info "$TMP/recovered.mcap" --json >"$TMP/rec.json"
check "the recovered file has the graph attachment" grep -q '"name": "graph.resolved.yaml"' "$TMP/rec.json"
check "the recovered file has all recovered messages" grep -q "\"messages\": $n," "$TMP/rec.json"
check "recover refuses to overwrite its input" test "$(exit_code "$AF" bag recover "$REC" "$REC")" = 2

# --- a full disk (4 MiB tmpfs; needs root) ------------------------------------------------------
mkdir -p "$TMP/small"
if [ "$(id -u)" = 0 ] && mount -t tmpfs -o size=4m tmpfs "$TMP/small" 2>/dev/null; then
  code=$(exit_code "$AF" run graphs/examples/record_views.yaml --out "$TMP/full-run" --quiet --allow-write "$TMP/small" \
    --set "recording=$TMP/small/views.mcap")
  check "a full disk fails the run (got $code)" test "$code" = 1
  check "a full disk is reported with file and offset" grep -q "small/views.mcap: offset [0-9]*: cannot write a chunk .*(disk full)" "$TMP/err"
  check "the file on the full disk verifies" test "$(exit_code "$AF" bag verify "$TMP/small/views.mcap")" = 0
  "$AF" bag info "$TMP/small/views.mcap" --json >"$TMP/full.json"
  check "the file on the full disk holds messages" grep -qE '"messages": [1-9][0-9]*,' "$TMP/full.json"
  umount "$TMP/small"
else
  echo "NOTE: full-disk check not run here (needs root to mount a tmpfs); the writer's full-disk"
  echo "      handling is covered by mcap_format_tests (McapWriter.FullDiskGivesErrorAndValidFile)"
fi

echo "mcap_cli_test: $pass passed, $fail failed"
[ "$fail" = 0 ]
