# Kitchen with the conditional 1-D temporal U-Net denoiser (network type unet1d), the
# width square_low_unet_ddpm.yaml uses ([32, 64, 128], kernel 5, 8 groups): the residual
# MLPs of kitchen_ddpm.yaml (256 and 512 wide) end most samples between the four
# sub-task clusters, where no object is. The same 300 scripted demonstrations
# (sgad-demos --task kitchen --variance low --episodes 300 --seed 1), obs_min_range 0.1
# (the narrow quaternion dimensions), DDPM, 100 steps, squaredcos_cap_v2, epsilon
# prediction, lr 5e-4 (untuned).
#   sgad-train --config configs/policy/kitchen_unet_ddpm.yaml --dataset <demos> --out <ckpt>
# Measured: not yet (static Kitchen, random sampler, h = 8, 50 episodes,
# configs/rollout/kitchen_static.yaml; the bar is p4 >= 0.60).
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
