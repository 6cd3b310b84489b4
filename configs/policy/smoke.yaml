# A tiny, fast configuration for smoke tests and examples (trains in seconds).
policy:
  obs_horizon: 2
  horizon: 8
  action_horizon: 4
  obs_keys: [keypoint, agent_pos]
  network: {hidden_dim: 64, num_blocks: 2, time_embed_dim: 16}
  scheduler: {type: ddim, diffusion: {ddim_steps: 10}}
train:
  num_steps: 200
  batch_size: 64
  warmup_steps: 20
  val_ratio: 0.1
  val_every: 100
  checkpoint_every: 100
  optimizer: {lr: 1.0e-3}
