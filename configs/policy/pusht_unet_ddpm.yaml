# PushT (keypoints) diffusion policy with the conditional 1-D temporal U-Net denoiser
# (network type unet1d, model/unet_denoiser.h), Diffusion Policy's network, at a CPU
# width: down_dims [64, 128, 256] (Diffusion Policy's PushT uses [256, 512, 1024] and a
# 256-wide step embedding), kernel 5, 8 groups. Everything else is pusht_ddpm.yaml's
# recipe: DDPM, 100 steps, squaredcos_cap_v2, epsilon prediction, 60k steps at lr 5e-4.
# Not trained yet: no measured numbers.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [keypoint, agent_pos]
  network: {type: unet1d, time_embed_dim: 64, down_dims: [64, 128, 256], kernel_size: 5, n_groups: 8}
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
