# The quality bar of models/kitchen_strong.h5: p4 (success: four sub-tasks completed) >= 0.60. Static kitchen, random
# sampler, action horizon 8, 50 seeded lockstep episodes on two simulator processes
# (the seeds of pusht_static.yaml). --checkpoint models/kitchen_weak.h5 measures the weak model.
checkpoint: models/kitchen_strong.h5
weak_checkpoint: models/kitchen_weak.h5
task: kitchen
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
out_dir: build/rollout_kitchen_static
