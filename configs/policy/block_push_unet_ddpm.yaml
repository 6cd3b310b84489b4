# BlockPush with the conditional 1-D temporal U-Net denoiser (network type unet1d), the
# width square_low_ddpm.yaml uses ([32, 64, 128], kernel 5, 8 groups): the residual
# MLP of block_push_ddpm.yaml blurs the expert's four modes (which block first x which
# target), so the pusher meets a block off its centre line. On 1000 scripted
# demonstrations (sgad-demos --task block_push --episodes 1000 --seed 1) with the four
# orientation keys dropped (random yaws the expert never uses; the best MLP run used the
# same), DDPM, 100 steps, squaredcos_cap_v2, epsilon prediction, lr 5e-4 (untuned).
#   sgad-train --config configs/policy/block_push_unet_ddpm.yaml --dataset <demos> --out <ckpt>
# Measured (static BlockPush, random sampler, h = 8, 50 episodes,
# configs/rollout/block_push_static.yaml via sudo scripts/measure_models.sh --task block_push
# --models <dir with the checkpoint as block_push_strong.h5> --only strong), 2026-12-22:
#   step 10000: score 0.040 +- 0.039, p2 0.00 [0.00, 0.07];
#   step 20000 (this file's end): score 0.060 +- 0.055, p2 0.02 [0.00, 0.10], 0 diverged.
# BELOW THE BAR (p2 0.70), and no better than the residual MLP's best run (p2 0.02 at 40000
# steps on the same demonstrations): the denoiser's form is not what keeps BlockPush from
# its modes.
# Checked next, 2026-12-22 (sgad-rollout with configs/rollout/block_push_static.yaml and
# --set episodes=20 unless named otherwise):
#   the step-20000 model at h = 1, 2 and 4: score 0.075, 0.075, 0.100: not the open-loop
#   chunk; with selfgad (G 4000) 0.050 and coherence (8 samples) 0.025: not switching
#   between modes across chunks either. Recorded episodes (--set record=true) show the
#   pusher meeting the block off its line, the block left behind, and the pusher then
#   wandering near the target zones, a state no demonstration visits;
#   recovery data: 1000 demonstrations with executed-action noise (sgad-demos --task
#   block_push --episodes 1000 --seed 1 --action-noise 0.2: 999 kept, 65 steps on average
#   against 44) on block_push_ddpm.yaml's residual MLP without the orientation keys, 40000
#   steps, 50 episodes: score 0.020 +- 0.028, p2 0.00 [0.00, 0.07]. No better.
# Next: this U-Net on the noisy demonstrations; a slower expert (its pushes are 2 cm a
# step, so a 1 cm error loses the block); position rather than delta actions.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [block_translation, block2_translation, effector_translation, effector_target_translation,
             target_translation, target2_translation]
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
