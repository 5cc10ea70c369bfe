#!/usr/bin/env bash
# The `secure` DDS profile across three hosts simulated here (tests/integration/lib/netns_hosts.sh:
# network namespaces joined by a bridge, each with its own /dev/shm, so that every sample crosses
# the bridge as a packet). A lab's
# files come from tools/dds_security/make_lab_pki.sh. Checks:
#  - a gather with the simulator server on host 1 and the experiment on host 3, both
#    authenticated, gives the in-process gather's records byte for byte;
#  - on the wire it is encrypted: a capture on host 3's interface holds no tool name, where the
#    same gather over the plain network profile shows them (the control: the capture sees the
#    traffic);
#  - a participant without authentication (network profile) on host 2 discovers none of the
#    secure topics and receives nothing, and its requests get no answer;
#  - an identity of another lab (another CA) discovers nothing either;
#  - `observer`, authenticated but without permission to publish requests, cannot get one
#    executed: its client cannot even create the request writer, and the server served nothing.
# Needs root, iproute2's `ip` and `unshare`: without them it exits 77 (skipped, and counted so).
# Usage: dds_security_test.sh PATH/TO/affordflow   (run from the project root)
set -u
AF=$(readlink -f "$1")
. "$(dirname "$0")/lib/netns_hosts.sh"
if ! netns_hosts_available || ! command -v openssl >/dev/null; then
  echo "SKIP: needs root, ip, unshare and openssl"; exit 77
fi
netns_test_start 3

LAB="$TMP/lab"
check "make_lab_pki.sh makes a lab" bash tools/dds_security/make_lab_pki.sh "$LAB" >/dev/null
cat >"$TMP/g.yaml" <<'YAML'
name: small_gather
params:
  executor: {default: local}
nodes:
  poses: {type: sim_tool_poses, params: {tools: [rake0, hook1, stick2], phis: [0, 90]}}
  drag: {type: sim_action_trials, params: {action: drag, trials: 1, executor: "${executor}", wait_servers_s: 20}}
  table: {type: csv_sink, params: {path: t.csv}}
edges:
  - {from: poses.pose, to: drag.pose}
  - {from: drag.trials, to: table.record}
YAML
"$AF" run "$TMP/g.yaml" --out "$TMP/local" --quiet
check "the in-process gather runs" test -s "$TMP/local/t.csv"

# capture N IFACE OUT: counts the packets on host N's interface and the ones holding a tool name
# (raw AF_PACKET socket; stops when OUT.stop exists).
capture() {
  bash "$HOST_SH" "$1" python3 - "$2" "$3" <<'PY' &
import os, socket, sys
iface, out = sys.argv[1], sys.argv[2]
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(3))
s.bind((iface, 0))
s.settimeout(0.2)
open(out + ".ready", "w").close()
packets = size = plain = 0
while not os.path.exists(out + ".stop"):
    try:
        data = s.recv(65535)
    except socket.timeout:
        continue
    packets += 1
    size += len(data)
    plain += any(t in data for t in (b"rake0", b"hook1", b"stick2"))
open(out, "w").write(f"packets {packets} bytes {size} plaintext {plain}\n")
PY
  for _ in $(seq 1 100); do [ -e "$3.ready" ] && break; sleep 0.05; done
}
# gather PROFILE IDENTITY_SERVER IDENTITY_CLIENT NAME: the small gather with its simulator server
# on host 1 and the experiment on host 3, captured on host 3.
gather() {
  local profile=$1 server=$2 client=$3 name=$4
  bash "$HOST_SH" 1 env AFFORDFLOW_DDS_SECURITY_DIR="$LAB" AFFORDFLOW_DDS_IDENTITY="$server" \
    "$AF" sim serve --domain 21 --dds-profile "$profile" --name s1 >"$TMP/$name.serve.log" 2>&1 &
  local serve=$!
  capture 3 "${NS}v3" "$TMP/$name.capture"
  host 3 env AFFORDFLOW_DDS_SECURITY_DIR="$LAB" AFFORDFLOW_DDS_IDENTITY="$client" \
    "$AF" run "$TMP/g.yaml" --out "$TMP/$name" --set executor=dds --dds-domain 21 \
    --dds-profile "$profile" >"$TMP/$name.log" 2>&1
  echo $? >"$TMP/$name.code"
  touch "$TMP/$name.capture.stop"
  kill -INT "$serve"; wait "$serve"
  wait
}

gather secure simulator experiment secure
check "secure: the gather over the bridge exits 0 ($(cat "$TMP/secure.code"))" test "$(cat "$TMP/secure.code")" = 0
check "secure: its records are the in-process gather's, byte for byte" cmp -s "$TMP/local/t.csv" "$TMP/secure/t.csv"
check "secure: the server served every drag" grep -q "48 served (0 errors)" "$TMP/secure.serve.log"
read -r _ packets _ bytes _ plain <"$TMP/secure.capture"
echo "     secure capture: $packets packets, $bytes bytes, $plain with a tool name"
check "secure: the traffic crossed the bridge" test "$packets" -gt 100
check "secure: no packet holds a tool name in plain text" test "$plain" = 0

gather network simulator experiment plain
check "network (control): the gather exits 0" test "$(cat "$TMP/plain.code")" = 0
read -r _ packets _ bytes _ plain <"$TMP/plain.capture"
echo "     plain capture: $packets packets, $bytes bytes, $plain with a tool name"
check "network (control): the capture sees the tool names in plain text" test "$plain" -gt 0

# A participant without authentication, and an authenticated one without publish permission,
# beside a secure server.
bash "$HOST_SH" 1 env AFFORDFLOW_DDS_SECURITY_DIR="$LAB" AFFORDFLOW_DDS_IDENTITY=simulator \
  "$AF" sim serve --domain 22 --dds-profile secure --name s1 >"$TMP/guard.serve.log" 2>&1 &
serve=$!
sleep 2
host 2 "$AF" topics list --domain 22 --dds-profile network --wait 3 >"$TMP/unauth.topics" 2>&1
check "unauthenticated: discovers none of the secure topics" grep -q "(no topics on domain 22" "$TMP/unauth.topics"
host 2 "$AF" topics echo /affordflow/sim/servers --domain 22 --dds-profile network --count 1 \
  --timeout 3 >"$TMP/unauth.echo" 2>&1
check "unauthenticated: receives no heartbeat" grep -q "no publisher of /affordflow/sim/servers" "$TMP/unauth.echo"
host 2 "$AF" run "$TMP/g.yaml" --out "$TMP/unauth" --set executor=dds --set drag.wait_servers_s=3 \
  --dds-domain 22 --dds-profile network --quiet >"$TMP/unauth.log" 2>&1
check "unauthenticated: its gather fails (no server answers)" test $? = 1
check "... saying so" grep -q "no simulator server (affordflow sim serve) answered" "$TMP/unauth.log"
bash tools/dds_security/make_lab_pki.sh "$TMP/lab2" >/dev/null
host 2 env AFFORDFLOW_DDS_SECURITY_DIR="$TMP/lab2" AFFORDFLOW_DDS_IDENTITY=experiment \
  "$AF" topics list --domain 22 --dds-profile secure --wait 3 >"$TMP/lab2.topics" 2>&1
check "another lab's identity (another CA) discovers none of the topics" \
  grep -q "(no topics on domain 22" "$TMP/lab2.topics"
host 2 env AFFORDFLOW_DDS_SECURITY_DIR="$LAB" AFFORDFLOW_DDS_IDENTITY=observer \
  "$AF" run "$TMP/g.yaml" --out "$TMP/observer" --set executor=dds --set drag.wait_servers_s=3 \
  --dds-domain 22 --dds-profile secure --quiet >"$TMP/observer.log" 2>&1
check "observer: its gather fails" test $? = 1
check "observer: ... because it may not publish requests" \
  grep -q "cannot create the simulator client's DDS endpoints (the writer of rt/affordflow/sim/request): with the secure profile" "$TMP/observer.log"
check "... as Fast DDS's access control says" grep -q "rt/affordflow/sim/request topic not found in allow rule" "$TMP/observer.log"
kill -INT "$serve"; wait "$serve"
check "the secure server executed none of their requests" grep -q "stops: 0 served (0 errors), 0 malformed" "$TMP/guard.serve.log"
check "a missing identity is a clear error" bash -c "AFFORDFLOW_DDS_SECURITY_DIR='$LAB' AFFORDFLOW_DDS_IDENTITY=nobody \
  '$AF' topics list --dds-profile secure --wait 0.1 2>&1 | grep -q 'nobody_cert.pem is missing'"

for f in secure.log secure.serve.log observer.log unauth.log unauth.topics guard.serve.log; do
  [ "$fail" = 0 ] || { echo "--- $f"; tail -n 20 "$TMP/$f"; }
done
echo "dds_security_test: $pass passed, $fail failed"
[ "$fail" = 0 ]
