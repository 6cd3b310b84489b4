# Private network namespaces for demos and scripted runs (DESIGN §6). Source this file.
#
#   netns_host NAME              a host: lo up, multicast route on lo (udpm ttl=0)
#   netns_lan HOST...            join hosts into a LAN 10.78.0.0/24 through a bridge in its
#                                own switch namespace; multicast routes move to eth0 (ttl=1)
#   netns_exec NAME CMD...       run CMD inside host NAME
#   netns_cleanup                kill everything inside and delete the namespaces
#
# Nothing is created in the caller's namespace. netns_cleanup runs on EXIT, INT and TERM.
# Needs root and iproute2.

SGAD_NETNS_PREFIX="sgaddemo-$$-"
SGAD_NETNS_LIST=()

netns_name() { echo "${SGAD_NETNS_PREFIX}$1"; }

netns_cleanup() {
  local ns pid
  for ns in "${SGAD_NETNS_LIST[@]}"; do
    for pid in $(ip netns pids "$ns" 2>/dev/null); do kill -9 "$pid" 2>/dev/null || true; done
  done
  for ns in "${SGAD_NETNS_LIST[@]}"; do ip netns del "$ns" 2>/dev/null || true; done
  SGAD_NETNS_LIST=()
}
trap netns_cleanup EXIT
trap 'netns_cleanup; exit 130' INT TERM

netns_require_root() {
  if [ "$(id -u)" -ne 0 ]; then
    echo "network namespaces need root: run this script with sudo" >&2
    exit 2
  fi
  command -v ip >/dev/null || { echo "iproute2 is missing (scripts/install_deps.sh)" >&2; exit 2; }
}

netns_host() {
  local ns
  ns=$(netns_name "$1")
  ip netns add "$ns"
  SGAD_NETNS_LIST+=("$ns")
  ip -n "$ns" link set lo up
  ip -n "$ns" route add 224.0.0.0/4 dev lo
}

netns_lan() {
  local sw i=0 host ns
  sw=$(netns_name switch)
  ip netns add "$sw"
  SGAD_NETNS_LIST+=("$sw")
  ip -n "$sw" link add br0 type bridge mcast_snooping 0
  ip -n "$sw" link set br0 up
  for host in "$@"; do
    i=$((i + 1))
    ns=$(netns_name "$host")
    ip -n "$sw" link add "port$i" type veth peer name eth0 netns "$ns"
    ip -n "$sw" link set "port$i" master br0
    ip -n "$sw" link set "port$i" up
    ip -n "$ns" addr add "10.78.0.$i/24" dev eth0
    ip -n "$ns" link set eth0 up
    ip -n "$ns" route del 224.0.0.0/4 dev lo
    ip -n "$ns" route add 224.0.0.0/4 dev eth0
  done
}

netns_exec() {
  local ns
  ns=$(netns_name "$1")
  shift
  ip netns exec "$ns" "$@"
}
