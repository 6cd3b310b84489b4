<!-- The floating parallel gripper shared by the robomimic-like tasks, in metres; include
     it inside <worldbody> together with floating_gripper_actuators.xml at the top level.
     The base is a heavy free body that FloatingGripper drives kinematically: every
     physics step it sets the base's velocity to reach the next pose interpolated towards
     the action's OSC-like target, and overwrites the pose afterwards. (A mocap body would
     be simpler but has no velocity, so its fingers could not drag objects by friction.)
     The base origin is the grip point between the fingertips; two position-controlled
     slide fingers close along the base's local y axis. -->
<mujoco>
  <body name="gripper" pos="0 0 1.0">
    <freejoint name="gripper"/>
    <site name="grip" size="0.004" rgba="0 1 0 1"/>
    <geom name="palm" type="box" pos="0 0 0.04" size="0.015 0.06 0.01" mass="5"
          condim="4" friction="1.2 0.02 0.0001" rgba="0.3 0.3 0.3 1"/>
    <body name="finger_left" pos="0 0 0">
      <joint name="finger_left" type="slide" axis="0 1 0" range="0 0.045" limited="true" damping="4"/>
      <geom name="finger_left" type="box" pos="0 0.007 0.005" size="0.012 0.007 0.022" mass="0.05"
            condim="4" friction="1.2 0.02 0.0001" rgba="0.2 0.2 0.2 1"/>
    </body>
    <body name="finger_right" pos="0 0 0">
      <joint name="finger_right" type="slide" axis="0 -1 0" range="0 0.045" limited="true" damping="4"/>
      <geom name="finger_right" type="box" pos="0 -0.007 0.005" size="0.012 0.007 0.022" mass="0.05"
            condim="4" friction="1.2 0.02 0.0001" rgba="0.2 0.2 0.2 1"/>
    </body>
  </body>
</mujoco>
