<!-- Contact exclusions and finger actuators of floating_gripper_body.xml; include at the
     top level of the task model. -->
<mujoco>
  <contact>
    <exclude body1="finger_left" body2="finger_right"/>
    <exclude body1="gripper" body2="finger_left"/>
    <exclude body1="gripper" body2="finger_right"/>
  </contact>
  <actuator>
    <position name="finger_left" joint="finger_left" kp="300" ctrlrange="0 0.045" ctrllimited="true"/>
    <position name="finger_right" joint="finger_right" kp="300" ctrlrange="0 0.045" ctrllimited="true"/>
  </actuator>
</mujoco>
