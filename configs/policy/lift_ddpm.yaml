# Lift (floating gripper, robosuite-style low-dim observation) diffusion policy: the
# PushT recipe (residual-MLP denoiser; DDPM, 100 steps, squaredcos_cap_v2, epsilon
# prediction) on the Lift observation (19: eef pos, eef quat, finger qpos, object).
# The models in models/ are this config on 500 scripted demonstrations (variance low)
# (scripts/train_models.sh --task lift); the weak model is the run stopped at step 1000.
# Measured (validation loss; rollout on static Lift, random sampler, h=8, 50 episodes,
# configs/rollout/lift_static.yaml; success with its 95% Wilson interval): 6000 steps on
# 200 demos 0.039, success 0.80 [0.67, 0.89]; this file, 8000 steps on 500 demos: step
# 1000 (weak) 0.080, success 0.68 [0.54, 0.79]; step 8000 (strong) 0.029, success 0.92
# [0.81, 0.97].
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
  num_steps: 8000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 2000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
