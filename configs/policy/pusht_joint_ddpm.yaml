# PushT (keypoints) diffusion policy in the reference's layout: observations are predicted
# with the actions (each step [action (2); keypoints and agent position (20)], 22 wide) and
# the network takes no observation conditioning; the two observed steps are imposed on
# the trajectory before every network evaluation (inpainting). Self-GAD then guides the
# whole (observation, action) trajectory, as the paper's equation writes it. Otherwise the
# recipe of pusht_ddpm.yaml (residual MLP, DDPM 100 steps, squaredcos_cap_v2, epsilon).
# Measured (configs/rollout/pusht_joint_static.yaml: static PushT, random, h=8, 50
# episodes): 30000 steps on 500 demos, validation loss 0.163, score 0.102 +- 0.041
# (success 0.00); stopped at 2000 steps 0.084 +- 0.042. The residual MLP does not learn
# usable actions in this layout (the loss is dominated by the 280 predicted observation
# rows); not committed. Next: a wider network, an action-weighted loss, or the 1-D U-Net.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [keypoint, agent_pos]
  predict_obs: true
  obs_as_global_cond: false
  network: {type: residual_mlp, hidden_dim: 256, num_blocks: 3, time_embed_dim: 64}
  scheduler:
    type: ddpm
    diffusion: {num_train_steps: 100, beta_schedule: squaredcos_cap_v2, clip_sample: true, ddim_steps: 10, ddim_eta: 0.0}
train:
  num_steps: 30000
  batch_size: 256
  warmup_steps: 500
  seed: 0
  val_ratio: 0.02
  val_every: 1000
  checkpoint_every: 5000
  optimizer: {lr: 5.0e-4, beta1: 0.95, beta2: 0.999, eps: 1.0e-8, weight_decay: 1.0e-6}
  ema: {power: 0.75, inv_gamma: 1.0, min_decay: 0.0, max_decay: 0.9999}
