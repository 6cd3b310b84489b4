# PushT (keypoints) diffusion policy with EDM: sigma parameterization, Karras
# preconditioning and the Heun probability-flow ODE (the paper's section III).
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [keypoint, agent_pos]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: edm
    edm: {sigma_min: 0.002, sigma_max: 80.0, sigma_data: 0.5, rho: 7.0, p_mean: -1.2, p_std: 1.2, num_steps: 18, solver: heun}
train:
  num_steps: 20000
  batch_size: 256
  warmup_steps: 500
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 5000
