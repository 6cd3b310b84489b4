# Lift policy with flow matching (linear path, velocity target, 10 Euler steps), the
# formulation of the paper's GR00T-N1 section: the Lift DDPM recipe
# (configs/policy/lift_ddpm.yaml: network, data, optimizer, EMA, 8000 steps) with only the
# scheduler changed. models/lift_flow.h5 is this config on the Lift model's 500 scripted
# demonstrations, variance low (scripts/train_models.sh --task lift_flow).
# One change from the DDPM recipe's training: train.obs_min_range 0.1. The demonstrations
# keep the cube upright, so its quaternion's x and y span 4.6e-4 and the fitted
# normalizer scales them by about 4400; a cube the gripper tips then puts the network's
# input in the thousands and the flow head (which has no clip of its estimate, unlike
# DDPM) overflowed to non-finite actions. Widened to 0.1, those dimensions scale by 20.
# Measured (static Lift, random sampler, h=8, 50 episodes, configs/rollout/lift_static.yaml,
# sudo scripts/measure_models.sh --task lift_flow): with obs_min_range 0.1, val loss 0.063
# at step 8000, success 1.00 [0.93, 1.00], 0 held steps; without it, success 0.90 [0.79,
# 0.96] with 1824 held steps (non-finite chunks refused).
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [robot0_eef_pos, robot0_eef_quat, robot0_gripper_qpos, object]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: flow
    flow: {num_steps: 10}
train:
  num_steps: 8000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 2000
  obs_min_range: 0.1
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
