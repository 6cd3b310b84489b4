# The quality bar of models/block_push_strong.h5: p2 (success: both blocks in distinct targets) >= 0.70. Static block_push, random
# sampler, action horizon 8, 50 seeded lockstep episodes on two simulator processes
# (the seeds of pusht_static.yaml). --checkpoint models/block_push_weak.h5 measures the weak model.
checkpoint: models/block_push_strong.h5
weak_checkpoint: models/block_push_weak.h5
task: block_push
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
out_dir: build/rollout_block_push_static
