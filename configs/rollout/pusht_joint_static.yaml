# The quality bar of models/pusht_joint_strong.h5 (the policy that predicts observations
# with actions, configs/policy/pusht_joint_ddpm.yaml): static PushT, random sampler,
# action horizon 8, 50 seeded lockstep episodes on two simulator processes, as for
# models/pusht_strong.h5.
checkpoint: models/pusht_joint_strong.h5
weak_checkpoint: models/pusht_joint_weak.h5
task: push_t
sims: 2
episodes: 50
seed: 100000
clock: lockstep
samplers:
  - {name: random}
action_horizons: [8]
drift_speeds: [0.0]
out_dir: build/rollout_joint_static
