# Square with peg drift: the peg moves (0.001, 0.001) m per control step (2 cm/s at 20 Hz),
# reflecting inside x in [0.05, 0.30] m, y in [-0.20, 0.25] m, and is observed as obs/peg_pos.
drift:
  target: peg
  velocity_x: 0.001
  velocity_y: 0.001
horizon: 0  # 400 steps at 20 Hz
