# The main job, the paper's headline setting: dynamic PushT (the block drifts 1.5 mm per
# step in x and in y), action horizon 1, 400-step episodes, 50 seeded episodes per sampler
# on the same seeds: random, the paper's operator (selfgad with the reference code's
# defaults; beta is the reference's G, tuned on this setting: docs/samplers.md, "What
# decides whether the paper's operator helps"), and this project's proximal variant.
# Paths are relative to the directory sgad-rollout runs in (scripts/main_job.sh: the
# repository root). The main job starts afresh (resume: false); `--set resume=true`
# continues a killed one.
checkpoint: models/pusht_strong.h5
task: push_t
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
  - {name: selfgad, beta: 1000}
  - {name: selfgad_proximal, beta: 40}
action_horizons: [1]
drift_speeds: [1.5]
drift_target: block
sim_overrides: [task_config.horizon=400]
record: true
resume: false
out_dir: build/main_job
