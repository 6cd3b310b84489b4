# Square (NutAssemblySquare with the floating gripper) at dataset variance low under
# position control (task_config.control: position): square_low_ddpm.yaml's recipe (the
# temporal U-Net [32, 64, 128], DDPM 100 steps, lr 5e-4), trained 40000 steps, on the same
# expert's demonstrations recorded as 10-D goals (grip point, 6-D rotation, gripper;
# sgad-demos --task square --variance low --episodes 300 --seed 1 --control position:
# 300 of 300, 93.6 steps on average, the same motions as the delta demonstrations).
# Diffusion Policy found position control better for diffusion policies: a chunk of
# positions executed open loop does not add up its errors as a chunk of deltas does.
# The models in models/ are this config (scripts/train_models.sh --task
# square_low_position; the weak model is the run at step 1000); they serve only a
# position-control simulator (configs/rollout/square_low_position_static.yaml sets
# sim_overrides: [task_config.control=position]).
# Measured (static Square, random sampler, h = 8, 50 episodes,
# sudo scripts/measure_models.sh --task square_low_position).
# 20000 steps (2026-12-22; the models committed then):
#   step 10000: success 0.54 [0.40, 0.67];
#   step 20000: success 0.66 [0.52, 0.78], 1 diverged.
# 40000 steps (this file, 2026-12-25; snapshots of the run measured with the same rollout
# config and --checkpoint): step 10000 not measured, step 20000 0.62 [0.48, 0.74],
# step 30000 0.74 [0.60, 0.84], step 40000 (this file's end; strong) 0.70 [0.56, 0.81]
# (weak, the run at step 1000: 0.00 [0.00, 0.07], 3 of 50 diverged):
# the bar (0.70) is met, at its edge. Against the delta recipe on the same expert
# (square_low_ddpm.yaml: 0.48 [0.35, 0.61] at 20000) position control adds 0.18 at 20000
# steps; the longer schedule adds 0.04 more.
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
  num_steps: 40000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 1000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
