# The README's main job: dynamic PushT (the block drifts 1 mm per step in x and in y, the
# reference's perturbation), random sampling against Self-GAD at action horizon 1, 50
# seeded episodes each on two simulator processes, every episode recorded by sgad-logger.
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
  - {name: selfgad, beta: 40}
action_horizons: [1]
drift_speeds: [1.0]
drift_target: block
record: true
out_dir: build/main_job
