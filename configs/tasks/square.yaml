# Square with a floating parallel gripper (robosuite NutAssemblySquare). Drift target:
# peg (give it a velocity in m per control step to make the peg move; see square_peg_drift.yaml).
drift:
  target: none
horizon: 0  # 400 steps at 20 Hz
