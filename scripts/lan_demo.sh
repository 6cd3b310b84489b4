#!/usr/bin/env bash
# The LAN demo: sgad processes exchanging LCM traffic over udpm inside private network
# namespaces, first on one host (ttl=0), then between two hosts on a bridged LAN (ttl=1).
# Usage: sudo scripts/lan_demo.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="${1:-$root/build}"
ping="$build/bin/sgad-ping"
# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
[ -x "$ping" ] || { echo "missing $ping: build first" >&2; exit 2; }

count=500
single="$root/configs/lcm/single_host.yaml"
# configs/lcm/lan.yaml authenticates every message with a deployment key: make one for the demo.
key=$(mktemp -d /tmp/sgad_lan_demo.XXXXXX)/lcm.key
"$build/bin/sgad-keygen" --out "$key" >/dev/null
lan_args=(--config "$root/configs/lcm/lan.yaml" --set "lcm.key_file=$key")

echo "== one private host, udpm ttl=0 =="
netns_host solo
netns_exec solo "$ping" --config "$single" echo --id echo-solo --duration 60 2>/dev/null &
netns_exec solo "$ping" --config "$single" probe --id probe-solo --responder echo-solo --count $count

echo "== two hosts on a bridged LAN, udpm ttl=1 =="
netns_host policy
netns_host sim
netns_lan policy sim
netns_exec policy "$ping" "${lan_args[@]}" echo --id echo-policy --duration 60 2>/dev/null &
netns_exec sim "$ping" "${lan_args[@]}" echo --id echo-sim --duration 60 2>/dev/null &
echo -n "sim -> policy:  "
netns_exec sim "$ping" "${lan_args[@]}" probe --id probe-sim --responder echo-policy --count $count
echo -n "policy -> sim:  "
netns_exec policy "$ping" "${lan_args[@]}" probe --id probe-policy --responder echo-sim --count $count

rm -rf "$(dirname "$key")"

echo "== lcm-spy type discovery =="
if [ -x "$build/bin/sgad-spy" ]; then "$build/bin/sgad-spy" --check 2>/dev/null; fi
