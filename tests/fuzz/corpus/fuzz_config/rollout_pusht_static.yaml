# The quality bar of models/pusht_strong.h5: static PushT, random sampler, action horizon 8,
# 50 seeded lockstep episodes on two simulator processes.
checkpoint: models/pusht_strong.h5
weak_checkpoint: models/pusht_weak.h5
task: push_t
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
out_dir: build/rollout_static
