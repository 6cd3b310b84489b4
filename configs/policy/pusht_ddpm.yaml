# PushT (keypoints) diffusion policy: the Diffusion Policy low-dim recipe with the
# residual-MLP denoiser; DDPM, 100 steps, squaredcos_cap_v2, epsilon prediction.
# The models in models/ are this config on 500 scripted demonstrations
# (scripts/train_models.sh). Measured (validation loss; rollout score on static PushT,
# random sampler, h=8, 50 episodes): 20k steps at lr 1e-4 on 200 demos 0.059, 0.22;
# 30k steps at lr 5e-4 on 500 demos 0.040, 0.82; 60k steps (this file) 0.031, 0.96.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [keypoint, agent_pos]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: ddpm
    diffusion: {num_train_steps: 100, beta_schedule: squaredcos_cap_v2, clip_sample: true, ddim_steps: 10, ddim_eta: 0.0}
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
