# Square (NutAssemblySquare with the floating gripper) diffusion policy, dataset variance
# level low (paper Table 1): the PushT recipe (residual-MLP denoiser; DDPM, 100 steps,
# squaredcos_cap_v2, epsilon prediction) on the Square observation (19: eef pos, eef quat,
# finger qpos, object = nut pos, nut quat, gripper-to-nut). The models in models/ are
# this config on 300 scripted demonstrations at variance low
# (scripts/train_models.sh --task square_low); the weak model is the run stopped at
# step 1000.
# Measured (validation loss; static Square, random sampler, h=8, 50 episodes,
# configs/rollout/square_low_static.yaml), with num_steps 8000: step 1000 (weak) success
# 0.00 [0.00, 0.07]; step 6000 0.02 [0.00, 0.10]; step 8000 val 0.033, success 0.02
# [0.00, 0.10]. BELOW THE BAR (0.70), so no Square model is committed: the policy reaches
# the nut but closes its fingers 1-2 cm off the grasped bar (too high, and sideways),
# misses, and keeps re-grasping; its gripper command is fractional where the expert's
# is 0 or 1. That run was underfitted (80 passes over the 25675 windows, against about
# 270 for Lift and PushT). num_steps 30000: val 0.018, success 0.22 [0.13, 0.35] (still
# below). This file's 80000 steps (2026-12-15): val 0.0137 at step 40000 and 0.0114 at
# 80000; success 0.44 [0.31, 0.58] at the step-40000 checkpoint and 0.42 [0.29, 0.56] at
# the end (sudo scripts/measure_models.sh --task square_low --models <train_models.sh
# --out dir>; 1 of the 50 episodes ended when the policy's actions made the physics
# diverge). STILL BELOW THE BAR: past 40000 steps the loss falls and success does not.
# BlockPush and Kitchen show the same (their configs' comments: the residual MLP averages
# the expert's modes); a wider denoiser or the temporal U-Net is the next thing to try.
# The temporal U-Net (square_low_unet_ddpm.yaml, 2026-12-22) reached 0.56 [0.42, 0.69] in
# 20000 steps: see its comment.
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
