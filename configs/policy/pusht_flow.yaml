# PushT (keypoints) policy with flow matching (linear path, velocity target, 10 Euler
# steps), the formulation of the paper's GR00T-N1 section: the PushT DDPM recipe
# (configs/policy/pusht_ddpm.yaml: network, data, optimizer, EMA, 60k steps) with only
# the scheduler changed. models/pusht_flow.h5 is this config on the PushT model's 500
# scripted demonstrations (scripts/train_models.sh --task pusht_flow).
# Measured (static PushT, random sampler, h=8, 50 episodes, configs/rollout/pusht_static.yaml,
# sudo scripts/measure_models.sh --task pusht_flow): score 0.948 +- 0.030, success 0.38
# [0.26, 0.52], 0 held steps (the DDPM model: 0.961 +- 0.013, 0.32).
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [keypoint, agent_pos]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: flow
    flow: {num_steps: 10}
train:
  num_steps: 60000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 5000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
