# PushT with the design card's goal drift: the goal pose moves (1, 1) mm per control step,
# reflecting inside [156, 356] mm, and is observed as obs/goal_pose. Paper speeds: 0, 1, 1.5.
drift:
  target: goal
  velocity_x: 1.0
  velocity_y: 1.0
horizon: 0  # 400 under drift
