# models/square_low_position_strong.h5 (a position-control model) on its bar: success >= 0.70. Static square, random
# sampler, action horizon 8, 50 seeded lockstep episodes on two simulator processes
# (the seeds of pusht_static.yaml). --checkpoint models/square_low_position_weak.h5 measures the weak model.
checkpoint: models/square_low_position_strong.h5
weak_checkpoint: models/square_low_position_weak.h5
task: square
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
sim_overrides: [task_config.control=position]  # the model's actions are 10-D goals
out_dir: build/rollout_square_low_position_static
