# PushT (keypoints) policy with flow matching (linear path, velocity target, 10 Euler
# steps), the formulation of the paper's GR00T-N1 section.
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
  num_steps: 20000
  batch_size: 256
  warmup_steps: 500
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 5000
