<!-- Lift for selfgad (robosuite Lift with a floating parallel gripper), in metres. The
     gripper is models/floating_gripper_*.xml. The table top is at z = 0.8. -->
<mujoco model="lift">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81"/>
  <default>
    <geom condim="3" friction="1.2 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <joint damping="0" armature="0"/>
  </default>
  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" contype="0" conaffinity="0"/>
    <geom name="table" type="box" pos="0 0 0.775" size="0.4 0.4 0.025" rgba="0.6 0.45 0.3 1"/>

    <body name="cube" pos="0 0 0.82">
      <freejoint name="cube"/>
      <geom name="cube" type="box" size="0.02 0.02 0.02" density="1000" rgba="0.85 0.1 0.1 1"/>
    </body>

    <include file="floating_gripper_body.xml"/>
  </worldbody>
  <include file="floating_gripper_actuators.xml"/>
</mujoco>
