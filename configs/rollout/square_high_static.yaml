# The quality bar of models/square_high_strong.h5: measured and reported (no bar; lower than low variance is expected). Static square, random
# sampler, action horizon 8, 50 seeded lockstep episodes on two simulator processes
# (the seeds of pusht_static.yaml). --checkpoint models/square_high_weak.h5 measures the weak model.
checkpoint: models/square_high_strong.h5
weak_checkpoint: models/square_high_weak.h5
task: square
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
out_dir: build/rollout_square_high_static
