#!/usr/bin/env bash
# The main job: dynamic PushT (block drift 1.0 mm/step), random vs Self-GAD at action
# horizon 1, with the committed strong model. sgad-rollout starts the policy service, two
# simulators and a logger per configuration as separate processes, over udpm inside a
# private network namespace (one host, ttl=0), prints the comparison table, and the
# logger writes one HDF5 file per configuration.
# Usage: sudo scripts/main_job.sh [BUILD_DIR] [--set key=value ...]   (about 5 minutes on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build="$1"; shift; fi
# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
cd "$root"
netns_host lab
echo "== dynamic PushT: random vs selfgad, h=1, drift 1.0 (configs/rollout/pusht_dynamic.yaml) =="
netns_exec lab env LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0" \
  "$build/bin/sgad-rollout" --config configs/rollout/pusht_dynamic.yaml \
  --set out_dir="$build/main_job" "$@"
