#!/usr/bin/env bash
# The end-to-end demo: scripted PushT demonstrations -> a small diffusion policy trained in
# C++ -> the policy service and two simulator clients as separate processes over udpm in a
# private network namespace, first with the random sampler, then with Self-GAD.
# Usage: sudo scripts/pipeline_demo.sh [BUILD_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="${1:-$root/build}"
bin="$build/bin"
out="$build/main_job"
# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
mkdir -p "$out"

echo "== 1. scripted expert demonstrations (sgad-demos) =="
"$bin/sgad-demos" --task push_t --episodes 60 --seed 1 --out "$out/pusht_demos.hdf5" --quiet

echo "== 2. training a small policy (sgad-train, configs/policy/smoke.yaml) =="
"$bin/sgad-train" --dataset "$out/pusht_demos.hdf5" --config "$root/configs/policy/smoke.yaml" \
  --out "$out/pusht_smoke.h5" 2>&1 | tail -n 2

echo "== 3. policy service + 2 simulators over udpm (one private host, ttl=0) =="
netns_host lab
lcm=(--config "$root/configs/lcm/single_host.yaml")
run_sampler() {
  local sampler="$1"
  shift
  netns_exec lab "$bin/sgad-policy" "${lcm[@]}" --checkpoint "$out/pusht_smoke.h5" \
    --set server.sampler.name="$sampler" "$@" 2>"$out/policy_$sampler.log" &
  local policy=$!
  local sims=()
  for i in 0 1; do
    netns_exec lab "$bin/sgad-sim" "${lcm[@]}" --client "sim$i" --set task_config.horizon=150 \
      --set action_horizon=4 --set episodes=3 --set seed=$((100 + 10 * i)) \
      >"$out/sim${i}_$sampler.jsonl" 2>"$out/sim${i}_$sampler.log" &
    sims+=($!)
  done
  wait "${sims[@]}"
  kill -TERM "$policy" 2>/dev/null || true
  wait "$policy" 2>/dev/null || true
  cat "$out"/sim?_"$sampler".jsonl | python3 -c '
import json, sys
rows = [json.loads(line) for line in sys.stdin if line.strip()]
n = len(rows)
score = sum(r["score"] for r in rows) / n
held = sum(r["held_steps"] for r in rows)
print(f"  {sys.argv[1]:<8} episodes {n}  mean score {score:.3f}  held steps {held}")
' "$sampler"
}
run_sampler random
run_sampler selfgad --set server.sampler.beta=30
echo "(a 200-step smoke model: the point is the pipeline, not the score; logs in $out)"
