# The main job until 2026-12-15 (now configs/rollout/pusht_headline.yaml): dynamic PushT
# (the block drifts 1 mm per step in x and in y), random sampling against this project's
# proximal Self-GAD variant at action horizon 1, 50 seeded episodes each on two simulator
# processes, every episode recorded by sgad-logger. Its numbers are the README's earlier
# ones (selfgad_proximal is bit-identical to the selfgad of that time).
# Paths are relative to the directory sgad-rollout runs in (scripts/main_job.sh: the
# repository root).
checkpoint: models/pusht_strong.h5
task: push_t
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
  - {name: selfgad_proximal, beta: 40}  # the operator `selfgad` was until 2026-12-15
action_horizons: [1]
drift_speeds: [1.0]
drift_target: block
record: true
out_dir: build/main_job
