# Kitchen (Franka Kitchen multitask) with a floating parallel gripper. Drift target:
# kettle_goal (give it a velocity in m per control step to make the kettle's goal move;
# see kitchen_kettle_goal_drift.yaml).
drift:
  target: none
horizon: 0  # 280 steps at 12.5 Hz
