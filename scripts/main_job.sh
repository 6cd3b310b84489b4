#!/usr/bin/env bash
# The main job, the paper's headline: dynamic PushT (block drift 1.5 mm/step in x and y),
# action horizon 1, 400-step episodes, 50 seeds: random vs the paper's operator (selfgad,
# the reference code's defaults at a tuned G) vs this project's proximal variant
# (selfgad_proximal), with the committed strong model. sgad-rollout starts the policy
# service, two simulators and a logger per configuration as separate processes, over udpm
# inside a private network namespace (one host, ttl=0), prints the three-way table and the
# paired differences against random, and the logger writes one HDF5 file per configuration.
# Usage: sudo scripts/main_job.sh [BUILD_DIR] [--set key=value ...]   (about 5.5 minutes on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build"
if [ $# -gt 0 ] && [ "${1#--}" = "$1" ]; then build="$1"; shift; fi
# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
cd "$root"
netns_host lab
echo "== dynamic PushT, drift 1.5, h=1: random vs selfgad (paper) vs selfgad_proximal (ours) (configs/rollout/pusht_headline.yaml) =="
netns_exec lab env LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0" \
  "$build/bin/sgad-rollout" --config configs/rollout/pusht_headline.yaml \
  --set out_dir="$build/main_job" "$@"
