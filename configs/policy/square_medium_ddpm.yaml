# Square (NutAssemblySquare with the floating gripper) diffusion policy, dataset variance
# level medium (paper Table 1): square_low_ddpm.yaml's recipe (the temporal U-Net [32, 64,
# 128], DDPM, 100 steps, 20000 steps), so the levels compare (Fig. 5). The models in
# models/ are this config on 300 scripted demonstrations at variance medium
# (scripts/train_models.sh --task square_medium: sgad-demos --task square --variance medium
# --episodes 300 --seed 1); the weak model is the run stopped at step 1000.
# Measured (static Square, random sampler, h = 8, 50 episodes,
# configs/rollout/square_medium_static.yaml via sudo scripts/measure_models.sh --task
# square_medium), 2026-12-22, on demonstrations of the expert with the widened place gate (300
# of 300 succeeded): strong (step 20000) score 0.540 +- 0.143, success 0.54 [0.40, 0.67]; weak (step
# 1000) success 0.04 [0.01, 0.13]; 2 of the weak model's 50 episodes ended when the physics diverged.
# No bar for this level (the models issue asks for it measured and reported); low is
# 0.48 [0.35, 0.61] with the same recipe.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [robot0_eef_pos, robot0_eef_quat, robot0_gripper_qpos, object]
  network: {type: unet1d, time_embed_dim: 64, down_dims: [32, 64, 128], kernel_size: 5, n_groups: 8}
  scheduler:
    type: ddpm
    diffusion: {num_train_steps: 100, beta_schedule: squaredcos_cap_v2, clip_sample: true, ddim_steps: 10, ddim_eta: 0.0}
train:
  num_steps: 20000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 1000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
