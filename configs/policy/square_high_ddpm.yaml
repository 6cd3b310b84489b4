# Square (NutAssemblySquare with the floating gripper) diffusion policy, dataset variance
# level high (paper Table 1): the PushT recipe (residual-MLP denoiser; DDPM, 100 steps,
# squaredcos_cap_v2, epsilon prediction) on the Square observation (19: eef pos, eef quat,
# finger qpos, object = nut pos, nut quat, gripper-to-nut). The models in models/ are
# this config on 300 scripted demonstrations at variance high
# (scripts/train_models.sh --task square_high); the weak model is the run stopped at
# step 1000.
# Measured: not yet trained (the low-variance recipe misses its bar; see
# square_low_ddpm.yaml). The same recipe as low, so the levels compare.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [robot0_eef_pos, robot0_eef_quat, robot0_gripper_qpos, object]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: ddpm
    diffusion: {num_train_steps: 100, beta_schedule: squaredcos_cap_v2, clip_sample: true, ddim_steps: 10, ddim_eta: 0.0}
train:
  num_steps: 80000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 2000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
