#!/usr/bin/env bash
# Regenerates the trained policies in models/ from scratch, seeded, with the repository's
# own tools: scripted expert demonstrations (sgad-demos), then one sgad-train run of the
# task's configs/policy/<model>_ddpm.yaml. The weak model (for bid/contrast) is that run
# stopped early; the strong model resumes it to the end, which gives bit-identical weights
# to an uninterrupted run. Both are written inference-only (no optimizer state).
#
# Resumable: a killed run continues where it stopped. A dataset is written under a
# temporary name and renamed when complete, so a complete one is never regenerated; each
# training stage resumes from its latest checkpoint (written every train.checkpoint_every
# steps, atomically); a finished stage is not repeated. Changing a model's recipe line
# below or its config discards that model's work files (the next run starts it afresh).
#
# Usage: scripts/train_models.sh [--task MODEL]... [--build DIR] [--out DIR] [BUILD_DIR [OUT_DIR]]
#   MODEL: pusht, lift, square_low, square_medium, square_high, square (all three),
#          square_low_position, block_push, kitchen, pusht_flow, lift_flow, all (the default). Work files: BUILD_DIR/train_models/.
# Times on 2 cores shared with other builds (8 to 18 training steps/s): PushT about
# 20 minutes unloaded, Lift 8, Kitchen and BlockPush (the U-Net, 20000 steps at about
# 10 steps/s) 35 each, each Square model (the same U-Net, 20000 steps at 5.5 to 11
# steps/s) 30 to 60, square_low_position (40000 steps at 12 to 22 steps/s) about 55.
# PushT, Lift, Kitchen and square_low_position meet their quality bars so far (see each
# config's Measured comment); the others are written to OUT_DIR all the same.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# model | sgad-demos task | variance ("-": none) | demos | demo seed | weak step ("-": no
# weak model) | control (sgad-demos --control; "-": the task's default). A model named <base>_flow is configs/policy/<base>_flow.yaml trained on
# <base>'s demonstrations and written as models/<base>_flow.h5 (the flow-matching heads).
recipes="
pusht               push_t     -       500  1 2000 -
lift                lift       low     500  1 1000 -
pusht_flow          push_t     -       500  1 -    -
lift_flow           lift       low     500  1 -    -
square_low          square     low     300  1 1000 -
square_medium       square     medium  300  1 1000 -
square_high         square     high    300  1 1000 -
square_low_position square     low     300  1 1000 position
block_push          block_push -       1000 1 1000 -
kitchen             kitchen    low     300  1 1000 -
"
all_models=$(awk 'NF {print $1}' <<<"$recipes")

usage() { sed -n '13,16p' "$0" | sed 's/^# \{0,1\}//'; }

build="" models="" selected=()
positional=()
while (($#)); do
  case "$1" in
    --task) [[ $# -ge 2 ]] || { echo "train_models.sh: --task needs a model name" >&2; exit 2; }
            selected+=("$2"); shift 2 ;;
    --task=*) selected+=("${1#--task=}"); shift ;;
    --build) build="$2"; shift 2 ;;
    --out) models="$2"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    -*) echo "train_models.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
    *) positional+=("$1"); shift ;;
  esac
done
[[ -z "$build" && ${#positional[@]} -ge 1 ]] && build="${positional[0]}"
[[ -z "$models" && ${#positional[@]} -ge 2 ]] && models="${positional[1]}"
build="${build:-$root/build}"
models="${models:-$root/models}"
bin="$build/bin"
work="$build/train_models"
mkdir -p "$work" "$models"

# Expand the selection: "all" and "square" name several models; anything else must be one.
todo=()
((${#selected[@]})) || selected=(all)
for s in "${selected[@]}"; do
  case "$s" in
    all) todo+=($all_models) ;;
    square) todo+=(square_low square_medium square_high) ;;
    push_t) todo+=(pusht) ;;
    *) grep -qx "$s" <<<"$all_models" || {
         echo "train_models.sh: unknown model '$s' (valid: $(echo $all_models) square all)" >&2; exit 2; }
       todo+=("$s") ;;
  esac
done

# Generates the demonstrations of a recipe into $work/<model>_demos.hdf5 unless that file
# exists (it appears only when complete). The PushT file keeps its historical name.
make_demos() {
  local model=$1 task=$2 variance=$3 episodes=$4 seed=$5 control=$6
  local file="$work/${model}_demos.hdf5"
  [[ -f "$file" ]] && return 0
  local args=(--task "$task" --episodes "$episodes" --seed "$seed" --out "$file.partial" --quiet)
  local what="$task"
  if [[ "$variance" != "-" ]]; then
    args+=(--variance "$variance")
    what="$task, variance $variance"
  fi
  if [[ "$control" != "-" ]]; then
    args+=(--control "$control")
    what="$what, $control control"
  fi
  echo "== $model demonstrations: $what, $episodes episodes, seed $seed =="
  rm -f "$file.partial"
  "$bin/sgad-demos" "${args[@]}"
  mv "$file.partial" "$file"
}

# One seeded run per model: the weak stage stops at its step, the strong stage resumes it
# to train.num_steps. Each stage resumes from its own latest checkpoint if there is one
# (a finished stage then only rewrites its inference-only file, with the same bits).
train_model() {
  local model=$1 task=$2 variance=$3 episodes=$4 seed=$5 weak_steps=$6 control=$7
  local config="$root/configs/policy/${model}_ddpm.yaml" data_model=$model
  if [[ "$model" == *_flow ]]; then
    config="$root/configs/policy/${model}.yaml"
    data_model=${model%_flow}
  fi
  [[ -f "$config" ]] || { echo "train_models.sh: missing $config" >&2; exit 1; }
  local data="$work/${data_model}_demos.hdf5"
  local weak_ckpt="$work/${model}_weak_train.h5" strong_ckpt="$work/${model}_strong_train.h5"
  # The work files belong to one recipe: changed demonstration settings discard the
  # dataset and the checkpoints, a changed effective config (comments aside) or weak step
  # only the checkpoints.
  local demos_recipe="$task $variance $episodes $seed"
  [[ "$control" != "-" ]] && demos_recipe+=" $control"
  local train_recipe
  train_recipe="$demos_recipe $weak_steps $("$bin/sgad-train" --config "$config" --print-config | sha256sum | cut -c1-16)"
  if [[ "$(cat "$work/${data_model}_demos.recipe" 2>/dev/null)" != "$demos_recipe" ]]; then
    rm -f "$data" "$data.partial"
    echo "$demos_recipe" >"$work/${data_model}_demos.recipe"
  fi
  if [[ "$(cat "$work/${model}_train.recipe" 2>/dev/null)" != "$train_recipe" ]]; then
    rm -f "$weak_ckpt" "$strong_ckpt" "$weak_ckpt.tmp" "$strong_ckpt.tmp"
    echo "$train_recipe" >"$work/${model}_train.recipe"
  fi
  make_demos "$data_model" "$task" "$variance" "$episodes" "$seed" "$control"

  if [[ "$weak_steps" == "-" ]]; then
    echo "== $model: one run to the configured end =="
    local resume=()
    [[ -f "$strong_ckpt" ]] && resume=(--resume "$strong_ckpt")
    "$bin/sgad-train" --dataset "$data" --config "$config" "${resume[@]}" \
      --out "$strong_ckpt" --inference-out "$models/${model}.h5"
    ls -l "$models/${model}.h5"
    return 0
  fi

  echo "== $model weak model: the first $weak_steps steps of the run =="
  local resume=()
  [[ -f "$weak_ckpt" ]] && resume=(--resume "$weak_ckpt")
  "$bin/sgad-train" --dataset "$data" --config "$config" "${resume[@]}" \
    --stop-at "$weak_steps" --out "$weak_ckpt" --inference-out "$models/${model}_weak.h5"

  echo "== $model strong model: resumed to the configured end =="
  resume=(--resume "$weak_ckpt")
  [[ -f "$strong_ckpt" ]] && resume=(--resume "$strong_ckpt")
  "$bin/sgad-train" --dataset "$data" --config "$config" "${resume[@]}" \
    --out "$strong_ckpt" --inference-out "$models/${model}_strong.h5"
  ls -l "$models/${model}"_{weak,strong}.h5
}

for model in "${todo[@]}"; do
  read -r _ task variance episodes seed weak_steps control < <(awk -v m="$model" '$1 == m' <<<"$recipes")
  train_model "$model" "$task" "$variance" "$episodes" "$seed" "$weak_steps" "$control"
done
