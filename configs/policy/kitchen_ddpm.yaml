# Franka Kitchen (floating gripper, four sub-tasks per episode in any order) diffusion
# policy with the conditional 1-D temporal U-Net denoiser (network type unet1d) at the
# width two cores can train: down_dims [32, 64, 128], kernel 5, 8 groups. DDPM, 100 steps,
# squaredcos_cap_v2, epsilon prediction, lr 5e-4 (untuned), obs_min_range 0.1 (the narrow
# quaternion dimensions). The Kitchen observation (22: eef pos, eef quat, finger qpos, the
# six joint objects' states, the kettle's pose). The models in models/ are this config on
# 300 scripted demonstrations at variance low (microwave, kettle, light switch, slide
# cabinet, in all 24 orders; sgad-demos --task kitchen --variance low --episodes 300
# --seed 1), from scripts/train_models.sh --task kitchen; the weak model is the run
# stopped at step 1000.
#   sgad-train --config configs/policy/kitchen_ddpm.yaml --dataset <demos> --out <ckpt>
# Measured (static Kitchen, random sampler, h = 8, 50 episodes,
# configs/rollout/kitchen_static.yaml via sudo scripts/measure_models.sh --task kitchen;
# score = sub-tasks completed / 4, success = p4), 2026-12-22:
#   step 20000 (strong, this file's end): score 0.905 +- 0.052, p4 0.74 [0.60, 0.84],
#   0 diverged. Meets the bar (p4 >= 0.60).
#   step 1000 (weak): score 0.300 +- 0.063, p4 0.00 [0.00, 0.07]: 60 points lower in score, 74 in success.
# Every residual MLP below averaged the four first sub-tasks (p4 0.00 to 0.02); this
# U-Net, on the same demonstrations, completes all four in 74% of episodes.
#
# Before: the residual MLP (hidden_dim 256, num_blocks 3, time_embed_dim 64; 12000 steps,
# checkpoint_every 2000), on the same demonstrations. Its notes:
# (the PushT recipe; weak model at step 1000 as here).
# Measured (validation loss; static Kitchen, random sampler, h=8, 50 episodes,
# configs/rollout/kitchen_static.yaml; score = sub-tasks completed / 4, success = p4):
# step 1000 (weak) val 0.125 (step 2000), score 0.230 +- 0.055, p4 0.00 [0.00, 0.07];
# step 12000 (that run's end) val 0.063, score 0.240 +- 0.048, p4 0.00 [0.00, 0.07].
# BELOW THE BAR (p4 0.60): the policy completes about
# one sub-task per episode, as early in training as at its end.
# Checked afterwards (no mismatch found): the demonstrations' actions replayed open-loop
# through the simulator reproduce all 300 successes; no eef quaternion sign flips in the
# demonstrations. Narrow observation ranges exist (kettle z 0.0014 m, kettle quaternion
# x, y, w 0.015, 0.007, 0.0013, the three unused objects' joints 0.02: start jitter
# only), so train.obs_min_range 0.1 was tried: 12000 steps val 0.063, in-process (50
# episodes, random, h=8) score 0.185, p1 0.56, p2 0.18, p4 0.00: no change. The same
# for 40000 steps: val 0.057 (step 10000), 0.039 (step 20000), 0.031 (step 40000); step
# 10000 p1 0.62, p2 0.12; step 20000 p2 0.20, p3 0.06, p4 0.02; step 40000 with
# configs/rollout/kitchen_static.yaml (sgad-rollout): score 0.315 +- 0.069, p1 0.78, p2
# 0.36, p3 0.10, p4 0.02 [0.00, 0.10]. Longer training helps slowly; the bar is far.
# Why: the four first sub-tasks are averaged, not chosen. The reset state barely varies,
# so the first chunk must pick one of four destinations: 40 expert episodes from one
# reset are, after 12 steps, at one of four points (kettle, microwave, slide cabinet,
# light switch, 0.2 to 0.8 m apart), while 40 samples of the policy's first chunk (step
# 10000) mostly end near the middle of them, (-0.05, 0.42, 1.74), where no object is; in
# rollouts the gripper closes on nothing there and makes the kettle's motion beside the
# kettle. On its own training demonstrations the policy's executed actions are off by
# 82 to 98% of the actions' RMS at step 12000 (the gripper command 0.83 of 1.0) and 56
# to 72% (gripper 0.54) at step 40000. A wider residual MLP was tried next (2026-12-15,
# hidden_dim 512, num_blocks 4: 2.70M parameters against 0.61M; obs_min_range 0.1; the same
# demonstrations; in-process rollouts, 50 episodes, random, h=8): validation loss 0.0434 at
# step 5000 and 0.0244 at 12000 (the 256-wide run: 0.057 at 10000, 0.031 at 40000), but
# rollouts did not follow: score 0.320, p1 0.76, p2 0.38, p3 0.14, p4 0.00 from the step-6000
# checkpoint and 0.225, p1 0.58, p2 0.26, p3 0.06, p4 0.00 from step 12000. Width alone fits
# the data faster without choosing among the modes; the temporal U-Net (network.type unet1d)
# is the next thing to try.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [robot0_eef_pos, robot0_eef_quat, robot0_gripper_qpos, object_qpos, kettle_pose]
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
  obs_min_range: 0.1
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
