# BlockPush: two blocks into two targets in either order. No drift targets.
drift:
  target: none
horizon: 0  # 350 steps at 10 Hz
