#!/usr/bin/env bash
# The 4800-drag gather (graphs/experiments/gather_drag.yaml) in-process and on 1 and 2 local
# simulator servers (affordflow sim serve, one process each), REPS times each, interleaved;
# prints every wall time, the medians, the speed-up of 2 servers over 1, and the load before and
# after. Every run's drag_trials.csv is compared with the in-process one (cmp).
#   usage: tools/bench/sim_service.sh path/to/affordflow [REPS=3] [DOMAIN=90]
set -u
CLI=${1:?usage: sim_service.sh path/to/affordflow [reps] [domain]}
REPS=${2:-3}
DOM=${3:-90}
cd "$(dirname "$0")/../.."
G=graphs/experiments/gather_drag.yaml
W=$(mktemp -d /tmp/affordflow_simsvc_bench.XXXXXX)
echo "load before: $(uptime)"

serve() {  # serve N: start N servers on $DOM, pids in SERVERS
  SERVERS=()
  for k in $(seq 1 "$1"); do
    "$CLI" sim serve --domain "$DOM" --name "bench$k" > "$W/server$k.log" 2>&1 &
    SERVERS+=($!)
  done
  sleep 1
}
stop() { kill -TERM "${SERVERS[@]}" 2>/dev/null; wait "${SERVERS[@]}" 2>/dev/null; }

timed() {  # timed NAME ARGS...: runs the gather, prints the wall seconds
  local name=$1
  shift
  local t0 t1
  t0=$(date +%s.%N)
  "$CLI" run $G --out "$W/$name" --quiet "$@" > "$W/$name.log" 2>&1 || {
    echo "run $name failed:" >&2
    cat "$W/$name.log" >&2
    exit 1
  }
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}

median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }

LOCAL=() ONE=() TWO=()
for r in $(seq 1 "$REPS"); do
  LOCAL+=("$(timed local$r)")
  serve 1
  ONE+=("$(timed one$r --set executor=dds --dds-domain "$DOM")")
  stop
  serve 2
  TWO+=("$(timed two$r --set executor=dds --dds-domain "$DOM")")
  stop
  SPLIT=$(grep -ho "server bench[0-9] stops: [0-9]* served" "$W"/server*.log | awk '{print $2 "=" $4}' | tr '\n' ' ')
  for n in one$r two$r; do
    cmp -s "$W/local1/drag_trials.csv" "$W/$n/drag_trials.csv" || { echo "$n: records differ" >&2; exit 1; }
  done
  cmp -s "$W/local1/drag_trials.csv" "$W/local$r/drag_trials.csv" || { echo "local$r: records differ" >&2; exit 1; }
  echo "rep $r: in-process ${LOCAL[-1]} s, 1 server ${ONE[-1]} s, 2 servers ${TWO[-1]} s (drags per server: $SPLIT)"
done
ML=$(median "${LOCAL[@]}") M1=$(median "${ONE[@]}") M2=$(median "${TWO[@]}")
echo "medians of $REPS: in-process $ML s, 1 server $M1 s, 2 servers $M2 s; speed-up 2 vs 1: $(echo "scale=2; $M1 / $M2" | bc)x"
echo "records: every run's drag_trials.csv identical to the in-process one ($(wc -l < "$W/local1/drag_trials.csv") lines)"
echo "load after: $(uptime)"
rm -rf "$W"
