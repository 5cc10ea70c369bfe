# Hosts simulated on this machine, for the tests of what crosses a network: network namespaces
# ${NS}1..${NS}N joined by a bridge in a namespace of its own (${NS}sw), veth pairs, private
# addresses 10.77.0.1..N that exist only inside the test, multicast routed to the bridge, and a
# /dev/shm of each host's own, so that nothing goes through shared memory between hosts and every
# sample crosses the bridge as packets. Sourced by the tests; needs root, ip and unshare.
#   netns_hosts_up N DIR     make N hosts (DIR: the test's scratch directory)
#   host K COMMAND...        run COMMAND on host K (for the background: bash "$HOST_SH" K ...,
#                            whose $! is COMMAND's own pid)
#   host_link K up|down      connect host K to the bridge, or cut it off
#   host_loss K PERCENT      drop PERCENT % of the UDP packets host K receives (nftables); 0 = none
#   netns_hosts_down         kill every process of the hosts, remove them
#   netns_test_start N       for a test: a scratch directory TMP, N hosts, check NAME COMMAND...
#                            (counts pass/fail), and on exit the background jobs and the hosts
#                            ended and TMP removed (kept with AFFORDFLOW_KEEP_TMP=1); exits 77
#                            (skipped) when the hosts cannot be made
NS="afh$$"  # interface and namespace names: at most 15 characters

netns_hosts_available() {
  [ "$(id -u)" = 0 ] && command -v ip >/dev/null && command -v unshare >/dev/null
}

netns_hosts_up() {
  local n=$1 dir=$2 k
  NETNS_HOSTS=$n
  ip netns add "${NS}sw" || return 1
  ip -n "${NS}sw" link add br0 type bridge
  ip -n "${NS}sw" link set br0 up
  for k in $(seq 1 "$n"); do
    ip netns add "${NS}$k"
    ip link add "${NS}v$k" type veth peer name "${NS}p$k"
    ip link set "${NS}v$k" netns "${NS}$k"
    ip link set "${NS}p$k" netns "${NS}sw"
    ip -n "${NS}sw" link set "${NS}p$k" master br0 up
    ip -n "${NS}$k" link set lo up
    ip -n "${NS}$k" addr add "10.77.0.$k/24" dev "${NS}v$k"
    ip -n "${NS}$k" link set "${NS}v$k" up multicast on
    ip -n "${NS}$k" route add 224.0.0.0/4 dev "${NS}v$k"  # discovery's multicast
  done
  # Each step execs the next: a background host's $! is its command's pid, so signals reach it.
  HOST_SH="$dir/host.sh"
  cat >"$HOST_SH" <<SH
k=\$1; shift
exec ip netns exec "${NS}\$k" unshare -m bash -c 'mount -t tmpfs -o size=256m tmpfs /dev/shm && exec "\$@"' bash "\$@"
SH
}

host() { bash "$HOST_SH" "$@"; }

host_link() { ip -n "${NS}sw" link set "${NS}p$1" "$2"; }

host_loss() {
  local k=$1 pct=$2
  ip netns exec "${NS}$k" nft delete table inet affordflow_loss 2>/dev/null
  [ "$pct" = 0 ] && return 0
  ip netns exec "${NS}$k" nft add table inet affordflow_loss &&
  ip netns exec "${NS}$k" nft add chain inet affordflow_loss in \
    '{ type filter hook input priority 0; }' &&
  ip netns exec "${NS}$k" nft add rule inet affordflow_loss in meta l4proto udp \
    numgen random mod 100 '<' "$pct" counter drop
}

netns_hosts_down() {
  local k
  for k in $(seq 1 "${NETNS_HOSTS:-0}") sw; do
    ip netns pids "${NS}$k" 2>/dev/null | xargs -r kill -9 2>/dev/null
  done
  for k in $(seq 1 "${NETNS_HOSTS:-0}") sw; do ip netns del "${NS}$k" 2>/dev/null; done
}

check() {  # check NAME COMMAND...: passes when the command succeeds
  local name="$1"; shift
  if "$@"; then pass=$((pass + 1)); echo "ok   $name"; else fail=$((fail + 1)); echo "FAIL $name"; fi
}

netns_test_cleanup() {
  local pid
  for pid in $(jobs -p); do kill -9 "$pid" 2>/dev/null; done
  netns_hosts_down
  if [ -n "${AFFORDFLOW_KEEP_TMP:-}" ]; then echo "kept $TMP"; else rm -rf "$TMP"; fi
}

netns_test_start() {
  TMP=$(mktemp -d)
  pass=0
  fail=0
  trap netns_test_cleanup EXIT
  netns_hosts_up "$1" "$TMP" || { echo "SKIP: cannot create network namespaces here"; exit 77; }
}
