#!/usr/bin/env bash
# The simulator service over a network, across three hosts simulated here
# (tests/integration/lib/netns_hosts.sh: network namespaces joined by a bridge, each with its own
# /dev/shm, so that every request and result crosses the bridge as packets): simulator servers on
# hosts 1 (two workers) and 2, the gather on host 3. Each run must end, within its time bound, with
# drag_trials.csv byte-identical to the in-process gather's (nothing lost, nothing twice):
#  - over the network profile (multicast discovery);
#  - over a Fast DDS discovery server on host 3 (dds/profiles/discovery_client.xml's setup);
#  - with faults during the gather: 20 % of the UDP packets every host receives dropped
#    (nftables) throughout, every process of host 1 SIGKILLed after 20 % of the records, then
#    host 2, the last server, cut off from the bridge for 10 s after 50 % and reconnected.
# Not done: a 50 ms delay (tc netem): this machine's kernel has no sch_netem.
# The gather has 1 trial per tool-pose and direction (1200 drags); AFFORDFLOW_MANY_HOSTS_TRIALS=4
# runs the thesis's 4800. Needs root, ip, unshare and nft: without them it exits 77 (skipped).
# Usage: many_hosts_test.sh PATH/TO/affordflow   (run from the project root)
set -u
AF=$(readlink -f "$1")
. "$(dirname "$0")/lib/netns_hosts.sh"
if ! netns_hosts_available || ! command -v nft >/dev/null ||
   ! command -v fast-discovery-server >/dev/null; then
  echo "SKIP: needs root, ip, unshare, nft and fast-discovery-server"; exit 77
fi
TRIALS=${AFFORDFLOW_MANY_HOSTS_TRIALS:-1}
ROWS=$((50 * 3 * 8 * TRIALS))
netns_test_start 3

G=graphs/experiments/gather_drag.yaml
"$AF" run $G --out "$TMP/local" --set trials="$TRIALS" --quiet
check "the in-process gather writes $ROWS records" test "$(($(wc -l <"$TMP/local/drag_trials.csv") - 1))" = "$ROWS"

# rows NAME: records written so far by run NAME.
rows() { local n; n=$(wc -l <"$TMP/$1/drag_trials.csv" 2>/dev/null) || n=1; echo $((n > 0 ? n - 1 : 0)); }
# servers NAME PROFILE DOMAIN: sim serve on hosts 1 (2 workers) and 2.
servers() {
  bash "$HOST_SH" 1 "$AF" sim serve --workers 2 --domain "$3" --dds-profile "$2" --name h1 \
    >"$TMP/$1.h1.log" 2>&1 &
  S1=$!
  bash "$HOST_SH" 2 "$AF" sim serve --domain "$3" --dds-profile "$2" --name h2 >"$TMP/$1.h2.log" 2>&1 &
  S2=$!
}
# gather NAME PROFILE DOMAIN BOUND_S: the gather on host 3, in the background (pid GATHER).
gather() {
  bash "$HOST_SH" 3 timeout "$4" "$AF" run $G --out "$TMP/$1" --set trials="$TRIALS" \
    --set executor=dds --dds-domain "$3" --dds-profile "$2" >"$TMP/$1.log" 2>&1 &
  GATHER=$!
}
# finish NAME: waits for the gather, stops the servers, checks the records.
finish() {
  local name=$1 start=$2 code
  wait "$GATHER"; code=$?
  kill -INT "$S1" "$S2" 2>/dev/null; wait "$S1" "$S2" 2>/dev/null
  echo "     $name: exit $code after $(($(date +%s) - start)) s; $(grep -ho '[0-9]* served' "$TMP/$name".h*.log | tr '\n' ' ')"
  check "$name: the gather ends in its time bound with exit 0 (got $code)" test "$code" = 0
  check "$name: drag_trials.csv is the in-process one byte for byte" \
    cmp -s "$TMP/local/drag_trials.csv" "$TMP/$name/drag_trials.csv"
}

# --- the network profile -----------------------------------------------------------------------
servers network network 31
start=$(date +%s)
gather network network 31 300
finish network "$start"
check "network: both hosts served" bash -c "grep -q 'h1/[01] stops: [1-9]' '$TMP/network.h1.log' &&
  grep -q 'h2 stops: [1-9]' '$TMP/network.h2.log'"

# --- a discovery server on host 3 ----------------------------------------------------------------
sed 's|<address>192.168.1.10</address>|<address>10.77.0.3</address>|' dds/profiles/discovery_client.xml \
  >"$TMP/discovery_client.xml"
# The server itself (fastdds-tools), not the `fastdds discovery` wrapper, whose Python process
# does not pass SIGINT on.
bash "$HOST_SH" 3 fast-discovery-server -i 0 -l 10.77.0.3 -p 11811 >"$TMP/ds.log" 2>&1 &
DS=$!
sleep 1
servers discovery "$TMP/discovery_client.xml" 32
start=$(date +%s)
gather discovery "$TMP/discovery_client.xml" 32 300
finish discovery "$start"
kill -INT "$DS" 2>/dev/null
for _ in $(seq 1 50); do kill -0 "$DS" 2>/dev/null || break; sleep 0.1; done
kill -9 "$DS" 2>/dev/null; wait "$DS" 2>/dev/null

# --- faults during the gather --------------------------------------------------------------------
for k in 1 2 3; do host_loss "$k" 20; done
servers faults network 33
start=$(date +%s)
gather faults network 33 600
for _ in $(seq 1 3000); do [ "$(rows faults)" -ge $((ROWS / 5)) ] && break; sleep 0.1; done
at_kill=$(rows faults)
ip netns pids "${NS}1" | xargs -r kill -9
# Host 2 is now the only server: cut off, nothing serves for 10 s, and the client must wait for
# it (wait_servers_s is 60 s) and go on when it is back.
for _ in $(seq 1 3000); do [ "$(rows faults)" -ge $((ROWS / 2)) ] && break; sleep 0.1; done
at_cut=$(rows faults)
host_link 2 down
sleep 10
at_back=$(rows faults)
host_link 2 up
echo "     faults: host 1 killed at $at_kill records, host 2 cut off at $at_cut for 10 s ($at_back when it came back)"
finish faults "$start"
check "faults: host 1 was killed mid-gather" test "$at_kill" -lt "$at_cut"
check "faults: host 2 was cut off mid-gather, and nothing was served meanwhile" \
  test "$at_cut" -lt "$ROWS" -a "$((at_back - at_cut))" -le 8
check "faults: the client re-sent what the silent servers held" \
  grep -qE "\([1-9][0-9]* re-sent\)" "$TMP/faults.log"
dropped=$(for k in 1 2 3; do ip netns exec "${NS}$k" nft list table inet affordflow_loss 2>/dev/null; done |
  grep -o 'packets [0-9]*' | awk '{s += $2} END {print s + 0}')
echo "     faults: $dropped packets dropped"
check "faults: packets were dropped" test "$dropped" -gt 0

for f in network.log discovery.log faults.log faults.h1.log faults.h2.log ds.log; do
  [ "$fail" = 0 ] || { echo "--- $f"; tail -n 15 "$TMP/$f"; }
done
echo "many_hosts_test: $pass passed, $fail failed"
[ "$fail" = 0 ]
