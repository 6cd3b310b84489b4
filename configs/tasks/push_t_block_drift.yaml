# PushT with the reference's dynamic PushT: the block is shifted (1.5, 1.5) mm per
# control step. Paper speeds: 0, 1, 1.5.
drift:
  target: block
  velocity_x: 1.5
  velocity_y: 1.5
horizon: 0  # 400 under drift
