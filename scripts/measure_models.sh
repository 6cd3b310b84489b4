#!/usr/bin/env bash
# Measures the trained models in models/ on their quality bars: for each model, its
# configs/rollout/<model>_static.yaml (static task, random sampler, h=8, 50 seeded
# lockstep episodes, two simulators) with the strong and then the weak checkpoint.
# sgad-rollout runs inside a private network namespace (one host, ttl=0) and prints its
# table on stderr and one JSON line per run on stdout (score and its 95% interval
# half-width, success rate and its 95% Wilson interval); results also go to
# BUILD_DIR/measure_models/<model>_<strong|weak>/.
# Usage: sudo scripts/measure_models.sh [--task MODEL]... [--build DIR] [--only strong|weak] [--models DIR]
#   MODEL as scripts/train_models.sh takes it (default: every model with a rollout config
#   and a strong checkpoint; a config without one is listed as skipped;
#   a flow head such as pusht_flow is <base>_flow.h5 on <base>'s config, strong only);
#   --models: where the checkpoints are (default models/, e.g. train_models.sh --out DIR).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="$root/build"
selected=() variants=(strong weak) models=models
while (($#)); do
  case "$1" in
    --task) selected+=("$2"); shift 2 ;;
    --build) build="$2"; shift 2 ;;
    --only) variants=("$2"); shift 2 ;;
    --models) models="$2"; shift 2 ;;
    -h|--help) sed -n '9,13p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "measure_models.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
todo=()
if ((${#selected[@]} == 0)); then
  for f in "$root"/configs/rollout/*_static.yaml; do
    m="$(basename "$f" _static.yaml)"
    if [[ -f "$root/$models/${m}_strong.h5" || -f "$models/${m}_strong.h5" ]]; then
      todo+=("$m")
    else
      echo "measure_models.sh: skipping $m: no $models/${m}_strong.h5 (not a committed model)" >&2
    fi
  done
else
  for s in "${selected[@]}"; do
    case "$s" in
      square) todo+=(square_low square_medium square_high) ;;
      push_t) todo+=(pusht) ;;
      *) todo+=("$s") ;;
    esac
  done
fi
# shellcheck source=lib/netns.sh
source "$root/scripts/lib/netns.sh"
netns_require_root
cd "$root"
netns_host measure
for model in "${todo[@]}"; do
  # A flow-matching head <base>_flow (one model, no weak one) runs <base>'s rollout config.
  base="${model%_flow}" model_variants=("${variants[@]}")
  [[ "$base" != "$model" ]] && model_variants=(flow)
  config="configs/rollout/${base}_static.yaml"
  [[ -f "$config" ]] || { echo "measure_models.sh: no $config" >&2; exit 2; }
  for variant in "${model_variants[@]}"; do
    ckpt="$models/${model}_${variant}.h5"
    [[ "$variant" == flow ]] && ckpt="$models/${model}.h5"
    [[ -f "$ckpt" ]] || { echo "measure_models.sh: no $ckpt" >&2; exit 2; }
    weak="$models/${base}_weak.h5"
    [[ -f "$weak" && "$variant" != flow ]] || weak="$ckpt"  # only bid and contrast use it
    echo "== $model $variant: sgad-rollout --config $config --checkpoint $ckpt ==" >&2
    netns_exec measure env LCM_DEFAULT_URL="udpm://239.255.76.67:7667?ttl=0" \
      "$build/bin/sgad-rollout" --config "$config" --checkpoint "$ckpt" --weak-checkpoint "$weak" \
      --set bin_dir="$build/bin" --out-dir "$build/measure_models/${model}_${variant}" --json --quiet
  done
done
