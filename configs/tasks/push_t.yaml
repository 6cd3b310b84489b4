# PushT, static goal (Diffusion Policy's reference task). TaskConfig: see simulator/task.h.
drift:
  target: none
horizon: 0  # 0: the task's default (300 steps; 400 under drift)
