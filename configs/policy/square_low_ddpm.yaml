# Square (NutAssemblySquare with the floating gripper) diffusion policy, dataset variance
# level low (paper Table 1), with the conditional 1-D temporal U-Net denoiser (network
# type unet1d) at a width two cores can train: down_dims [32, 64, 128], kernel 5, 8 groups
# (about 1.2M parameters; Diffusion Policy's robomimic runs use [256, 512, 1024]); DDPM,
# 100 steps, squaredcos_cap_v2, epsilon prediction, lr 5e-4 (untuned), on the Square
# observation (19: eef pos, eef quat, finger qpos, object = nut pos, nut quat,
# gripper-to-nut). The models in models/ are this config on 300 scripted demonstrations
# at variance low (scripts/train_models.sh --task square_low: sgad-demos --task square
# --variance low --episodes 300 --seed 1); the weak model is the run stopped at step 1000.
# square_medium_ddpm.yaml and square_high_ddpm.yaml are this recipe on their levels' data,
# so the levels compare (Fig. 5).
# Every measurement below until "With the place gate widened" used demonstrations of the
# expert before its place gate was widened (it lowered the nut within 2 mm and 0.02 rad of
# its place point; simulator/tasks/square/square_expert.cc), so they cannot be regenerated.
# Measured (static Square, random sampler, h = 8, 50 episodes,
# configs/rollout/square_low_static.yaml via
# sudo scripts/measure_models.sh --task square_low --models <dir with the checkpoint as
# square_low_strong.h5>), 2026-12-22:
#   step 10000: success 0.28 [0.17, 0.42];
#   step 20000 (this file's end): success 0.56 [0.42, 0.69], 0 diverged. BELOW THE BAR
#   (0.70), but above every residual-MLP run (below), at a quarter of its best run's steps.
# Earlier, the residual MLP of the PushT recipe (hidden 256, 3 blocks) on the same
# demonstrations: 8000 steps 0.02 [0.00, 0.10] (the fingers close 1-2 cm off the bar);
# 30000 steps 0.22 [0.13, 0.35]; 80000 steps 0.42 [0.29, 0.56] (0.44 at 40000: past it
# the loss falls and success does not).
# Then a new run with --set train.num_steps=40000 (the learning-rate schedule spans
# num_steps), measured the same way, 2026-12-22: step 20000 success 0.56 [0.42, 0.69],
# step 30000 0.52 [0.39, 0.65], step 40000 0.66 [0.52, 0.78], 0 diverged. Still below the
# bar, and the 50-episode intervals overlap from step 20000 on: more steps of this width
# add little.
# Then this file (20000 steps) on other demonstrations, measured the same way, 2026-12-22:
#   600 demonstrations (sgad-demos --task square --variance low --episodes 600 --seed 1):
#   step 10000 success 0.42 [0.29, 0.56], step 20000 0.58 [0.44, 0.71];
#   300 attempted with executed-action noise (--action-noise 0.05; 295 kept, 142 steps on
#   average against 94): step 10000 0.42 [0.29, 0.56], step 20000 0.46 [0.33, 0.60].
# Neither twice the demonstrations nor DART-style noise moves it past 0.56 to 0.66 beyond
# the intervals.
# Recorded failures of the 40000-step run (17 of 50; --set record=true): 2 never lift the
# nut, 8 drop it off the peg, 7 still hold it at carry height when the episode ends; 8 of
# the 15 had carried it within 5 mm of the peg's axis without lowering it. The expert
# lowered only within 2 mm and 0.02 rad of its seeded, unobserved place point, so its
# place gate was widened to 5 mm and 0.05 rad (square_expert.cc), on the guess that the
# policy could not tell when it would lower.
# With the place gate widened (the models in models/: this file on the new
# demonstrations, 300 of 300 succeeded, 93.6 steps on average), measured the same way,
# 2026-12-22: step 10000 success 0.38 [0.26, 0.52]; step 20000 (this file's end; strong)
# score 0.480 +- 0.143, success 0.48 [0.35, 0.61], 0 diverged; step 1000 (weak) 0.00
# [0.00, 0.07]. STILL BELOW THE BAR, and no better than before beyond the intervals: its
# failures are 8 never lifting the nut, 12 dropping it, 6 holding it in the air, so the
# gate was not what limits it. selfgad (G 250) at h = 8 on the same seeds: 0.50 [0.37,
# 0.63], so switching modes between chunks is not what limits it either. Next: the wider
# U-Net ([64, 128, 256], about 4x the cost), or more training seeds to see the spread.
# Training runs at 2 to 10 steps/s on this 2-core machine (10 alone, about 2.5 beside a
# sweep and a build): 20000 steps take 35 minutes to 2 hours.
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
