<!-- Square for selfgad (robosuite NutAssemblySquare with a floating parallel gripper), in
     metres. The gripper is models/floating_gripper_*.xml. The table top is at z = 0.8.
     The nut is a ring of four bars (outer 0.087 m, hole 0.057 m, 0.02 m tall) with a
     handle on its +x bar; its body origin is the ring centre at mid-height. The square
     peg (half-size 0.016 x 0.016 x 0.1, top 0.15 m above the table, as in robosuite) is a
     mocap body so that peg drift moves it kinematically; it does not collide with the
     table it stands in. Nut contacts have high friction with a torsional component
     (condim 4) and the no-slip solver runs a few iterations, so a grasped bar does not
     creep under the soft contacts; the peg has the contact priority and low friction, so
     the nut slides down it. Friction cones stay pyramidal: elliptic cones with condim 4
     made the nut resting on the table blow up in MuJoCo 2.2.2. -->
<mujoco model="square">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81" noslip_iterations="4"/>
  <default>
    <geom condim="3" friction="1.2 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001"/>
    <joint damping="0" armature="0"/>
    <default class="nut">
      <geom type="box" condim="4" friction="1.8 0.02 0.0001" density="500" rgba="0.75 0.55 0.1 1"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.1" contype="0" conaffinity="0"/>
    <geom name="table" type="box" pos="0 0 0.775" size="0.4 0.4 0.025" rgba="0.6 0.45 0.3 1"/>

    <body name="peg" mocap="true" pos="0.23 0.1 0.85">
      <geom name="peg" type="box" size="0.016 0.016 0.1" condim="3" friction="0.3 0.005 0.0001"
            priority="1" rgba="0.5 0.5 0.55 1"/>
    </body>

    <body name="nut" pos="-0.11 0.15 0.81">
      <freejoint name="nut"/>
      <geom name="nut_bar_left" class="nut" pos="0 0.036 0" size="0.0435 0.0075 0.01"/>
      <geom name="nut_bar_right" class="nut" pos="0 -0.036 0" size="0.0435 0.0075 0.01"/>
      <geom name="nut_bar_handle" class="nut" pos="0.036 0 0" size="0.0075 0.0285 0.01"/>
      <geom name="nut_bar_back" class="nut" pos="-0.036 0 0" size="0.0075 0.0285 0.01"/>
      <geom name="nut_handle" class="nut" pos="0.0635 0 0" size="0.02 0.0075 0.01"/>
      <site name="handle" pos="0.0635 0 0" size="0.003" rgba="0 0 1 1"/>
    </body>

    <include file="floating_gripper_body.xml"/>
  </worldbody>
  <contact>
    <exclude body1="world" body2="peg"/>
  </contact>
  <include file="floating_gripper_actuators.xml"/>
</mujoco>
