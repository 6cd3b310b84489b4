#!/usr/bin/env bash
# Regenerates the PushT policies in models/ from scratch, seeded, with the repository's
# own tools: scripted expert demonstrations (sgad-demos), then one sgad-train run of
# configs/policy/pusht_ddpm.yaml. The weak model (for bid/contrast) is that run stopped
# early; the strong model resumes it to the end, which gives bit-identical weights to an
# uninterrupted run. Both are written inference-only (no optimizer state).
# Usage: scripts/train_models.sh [BUILD_DIR] [OUT_DIR]   (about 20 minutes on 2 cores)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build="${1:-$root/build}"
models="${2:-$root/models}"
bin="$build/bin"
work="$build/train_models"
weak_steps=${SGAD_WEAK_STEPS:-2000}
mkdir -p "$work" "$models"

echo "== PushT demonstrations: 500 episodes, seed 1 =="
"$bin/sgad-demos" --task push_t --episodes 500 --seed 1 --out "$work/pusht_demos.hdf5" --quiet

echo "== weak model: the first $weak_steps steps of the run =="
"$bin/sgad-train" --dataset "$work/pusht_demos.hdf5" --config "$root/configs/policy/pusht_ddpm.yaml" \
  --stop-at "$weak_steps" --out "$work/pusht_weak_train.h5" \
  --inference-out "$models/pusht_weak.h5"

echo "== strong model: resumed to the configured end =="
"$bin/sgad-train" --dataset "$work/pusht_demos.hdf5" --config "$root/configs/policy/pusht_ddpm.yaml" \
  --resume "$work/pusht_weak_train.h5" --out "$work/pusht_strong_train.h5" \
  --inference-out "$models/pusht_strong.h5"
ls -l "$models"/pusht_*.h5
