# Kitchen with the kettle's goal (the top-left burner spot) drifting 1 mm per control step
# in x and in y, reflecting inside the counter bounds; the observation gains kettle_goal.
drift:
  target: kettle_goal
  velocity_x: 0.001
  velocity_y: 0.001
horizon: 0  # 280 steps at 12.5 Hz
