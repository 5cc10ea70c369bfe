#!/usr/bin/env bash
# A soak run (not a CI test): for MINUTES, at the same time,
#   - a DDS edge: 5000-point clouds with normals at 30 Hz from one process to another with the
#     engine's edge QoS and codec (bench_dds --soak: a report a minute of the clouds received,
#     the latency median / p99 / max and both processes' resident memory);
#   - the simulator service under load: `affordflow sim serve --workers 2`, and 4800-drag
#     gathers (graphs/experiments/gather_drag.yaml, executor dds) one after another, each
#     compared byte for byte with the in-process gather, each one's wall time kept;
#   - the resident memory of the serve supervisor and its workers, every 10 s.
# Prints a summary: lost clouds, latency p99 per minute, gathers identical or not and their
# times, and memory after the first minute (warm-up) against the end.
# Usage: tools/soak.sh [MINUTES=10] [DOMAIN=96]   (from a build: build/bin/affordflow, bench_dds)
set -u
cd "$(dirname "$0")/.."
MIN=${1:-10}
DOM=${2:-96}
AF=build/bin/affordflow
BENCH=build/bin/bench_dds
for b in "$AF" "$BENCH"; do
  [ -x "$b" ] || { echo "soak: $b is not built (cmake --build --preset release)" >&2; exit 2; }
done
W=$(mktemp -d /tmp/affordflow_soak.XXXXXX)
echo "soak: ${MIN} min, domains $DOM (edge) and $((DOM + 1)) (simulator service), work dir $W"
echo "load before: $(uptime)"
G=graphs/experiments/gather_drag.yaml
"$AF" run "$G" --out "$W/reference" --quiet || { echo "soak: the in-process gather failed" >&2; exit 1; }

END=$(($(date +%s) + MIN * 60))
"$BENCH" --domain "$DOM" --rate 30 --seconds $((MIN * 60)) --soak 60 >"$W/edge.log" 2>&1 &
EDGE=$!
"$AF" sim serve --workers 2 --domain $((DOM + 1)) >"$W/serve.log" 2>&1 &
SERVE=$!
sleep 2

# Memory of the serve supervisor and its workers every 10 s: seconds, pid, kB.
(
  t0=$(date +%s)
  while kill -0 "$SERVE" 2>/dev/null; do
    for p in "$SERVE" $(pgrep -P "$SERVE"); do
      kb=$(awk '/^VmRSS:/ {print $2}' "/proc/$p/status" 2>/dev/null)
      [ -n "$kb" ] && echo "$(($(date +%s) - t0)) $p $kb"
    done
    sleep 10
  done
) >"$W/serve_rss.txt" &
SAMPLER=$!

n=0
same=0
: >"$W/gathers.txt"
while [ "$(date +%s)" -lt "$END" ]; do
  t0=$(date +%s.%N)
  if "$AF" run "$G" --set executor=dds --dds-domain $((DOM + 1)) --out "$W/gather" \
      --quiet >"$W/gather.log" 2>&1 && cmp -s "$W/reference/drag_trials.csv" "$W/gather/drag_trials.csv"; then
    same=$((same + 1))
  else
    echo "gather $n differs or failed:"; tail -n 5 "$W/gather.log"
  fi
  t1=$(date +%s.%N)
  n=$((n + 1))
  echo "$t1 - $t0" | bc >>"$W/gathers.txt"
  rm -rf "$W/gather"
done
wait "$EDGE"
EDGE_RC=$?
kill -INT "$SERVE"
wait "$SERVE"
kill "$SAMPLER" 2>/dev/null
wait "$SAMPLER" 2>/dev/null

echo
echo "== DDS edge (bench_dds --soak, exit $EDGE_RC)"
grep -E "^window|^latency|lost|held back" "$W/edge.log"
echo
echo "== simulator service: $n gathers of 4800 drags, $same byte-identical to the in-process one"
sort -g "$W/gathers.txt" | awk '{a[NR]=$1} END {if (NR) printf "wall s: min %.1f, median %.1f, max %.1f\n", a[1], a[int((NR+1)/2)], a[NR]}'
grep -E "served" "$W/serve.log" | head -n 4
echo
echo "== resident memory of sim serve (kB): after the first minute and at the end, per process"
awk '{ if ($1 >= 60 && !($2 in warm)) warm[$2] = $3; last[$2] = $3; peak[$2] = ($3 > peak[$2] ? $3 : peak[$2]) }
     END { for (p in last) printf "  pid %s: %s after warm-up, %s at the end (%+d), peak %s\n", p, warm[p], last[p], last[p] - warm[p], peak[p] }' \
  "$W/serve_rss.txt"
echo "load after: $(uptime)"
echo "logs: $W"
