# BlockPush (multimodal block pushing, two blocks into two targets in either order)
# diffusion policy: the PushT recipe (residual-MLP denoiser; DDPM, 100 steps,
# squaredcos_cap_v2, epsilon prediction) on IBC's observation keys (16). The models in
# models/ are this config on 300 scripted demonstrations
# (scripts/train_models.sh --task block_push); the weak model is the run stopped at
# step 1000.
# Measured (validation loss; static BlockPush, random sampler, h=8, 50 episodes,
# configs/rollout/block_push_static.yaml): step 1000 (weak) val 0.177, p2 0.00
# [0.00, 0.07]; step 8000 (this file's end) val 0.128, score 0.000 (p1 0), p2 0.00
# [0.00, 0.07]; the same model at h=1 and h=4 (10 episodes each): p1 0. BELOW THE BAR
# (p2 0.70), so no BlockPush model is committed: the pusher heads straight for the
# target zones, brushing the first block, and wanders there without ever getting
# behind a block. The loss stays 4x PushT's (the two blocks x two orders are four
# modes).
# Checked afterwards (no mismatch found): the demonstrations' actions replayed open-loop
# through the simulator reproduce all 300 successes (the action is the same delta of the
# effector target in demos and rollouts); the expert succeeds 300/300 and 1000/1000
# (mean 44 steps an episode); observation keys, order and units agree with the task's.
# Then tried (in-process rollouts of 50 episodes, random, h=8, unless named otherwise):
# this file retrained (val 0.128): p1 0.00; the four orientation keys dropped (random
# yaws the expert never uses) on 1000 demonstrations, 8000 steps: val 0.120, p1 0.02;
# the same for 40000 steps: val 0.076, p1 0.08 (h=1: 0.06), p2 0.00, and with
# configs/rollout/block_push_static.yaml (sgad-rollout): score 0.040 +- 0.048, p1 0.06,
# p2 0.02 [0.00, 0.10]. So the loss falls but the rollouts barely move. Why: the four
# modes are blurred. From one reset state, the expert's pusher is at one of four points
# after 6 steps (which block first x straight or crossed target, 4 to 6 cm apart),
# while 40 samples of the 40000-step policy's first chunk spread continuously between
# the straight and crossed points of each block; the pusher meets the block 1 to 2 cm
# off the line through its centre, the block slides off, and the next chunks push on
# past it towards the targets. On its own training demonstrations the policy's executed
# actions (each window's first 8 from the demo's observations) are off by 1.2 cm RMS,
# about 70% of the actions' own RMS, at 8000 and at 40000 steps alike. A denoiser that
# separates these modes (wider, or the temporal U-Net), or an expert with fewer,
# farther-apart modes, is the next thing to try; longer training of this recipe alone
# is not enough.
policy:
  obs_horizon: 2
  horizon: 16
  action_horizon: 8
  obs_keys: [block_translation, block_orientation, block2_translation, block2_orientation,
             effector_translation, effector_target_translation, target_translation,
             target_orientation, target2_translation, target2_orientation]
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
