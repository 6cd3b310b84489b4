# Lift with a floating parallel gripper (robosuite Lift). No drift targets.
drift:
  target: none
horizon: 0  # 400 steps at 20 Hz
