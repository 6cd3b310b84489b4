# Franka Kitchen (floating gripper, four sub-tasks per episode in any order) diffusion
# policy: the PushT recipe (residual-MLP denoiser; DDPM, 100 steps, squaredcos_cap_v2,
# epsilon prediction) on the Kitchen observation (22: eef pos, eef quat, finger qpos,
# the six joint objects' states, the kettle's pose). The models in models/ are this
# config on 300 scripted demonstrations at variance low (microwave, kettle, light switch,
# slide cabinet, in all 24 orders) (scripts/train_models.sh --task kitchen); the weak
# model is the run stopped at step 1000.
# Measured (validation loss; static Kitchen, random sampler, h=8, 50 episodes,
# configs/rollout/kitchen_static.yaml; score = sub-tasks completed / 4, success = p4):
# step 1000 (weak) val 0.125 (step 2000), score 0.230 +- 0.055, p4 0.00 [0.00, 0.07];
# step 12000 (this file's end) val 0.063, score 0.240 +- 0.048, p4 0.00 [0.00, 0.07].
# BELOW THE BAR (p4 0.60), so no Kitchen model is committed: the policy completes about
# one sub-task per episode, as early in training as at its end.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [robot0_eef_pos, robot0_eef_quat, robot0_gripper_qpos, object_qpos, kettle_pose]
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: ddpm
    diffusion: {num_train_steps: 100, beta_schedule: squaredcos_cap_v2, clip_sample: true, ddim_steps: 10, ddim_eta: 0.0}
train:
  num_steps: 12000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 2000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
