<!-- PushT for selfgad: a top-down, gravity-free table in millimetres, shaped like the
     Diffusion Policy pymunk reference. The agent is a heavy disk (a sphere in the z=0
     plane) whose velocity the task sets every physics step from a PD law, so it is
     kinematic with respect to the 1 kg T block; contacts are frictionless (condim 1).
     Walls bound the block at 5..506 mm; the agent does not collide with them.
     Collision bits: walls 2, block and agent 1 (block also accepts walls). -->
<mujoco model="push_t">
  <compiler angle="radian" inertiafromgeom="true"/>
  <option timestep="0.01" gravity="0 0 0" integrator="Euler"/>
  <size nconmax="40" njmax="120"/>
  <default>
    <geom condim="1" solref="0.02 1" solimp="0.95 0.99 0.001" rgba="0.8 0.8 0.8 1"/>
    <joint damping="0" armature="0" limited="false"/>
  </default>
  <worldbody>
    <light pos="256 256 800" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="256 256 -20" size="300 300 1" contype="0" conaffinity="0"
          rgba="1 1 1 1"/>
    <geom name="wall_left" type="box" pos="-5 256 0" size="10 266 20" contype="2" conaffinity="2"/>
    <geom name="wall_right" type="box" pos="516 256 0" size="10 266 20" contype="2" conaffinity="2"/>
    <geom name="wall_bottom" type="box" pos="256 -5 0" size="266 10 20" contype="2" conaffinity="2"/>
    <geom name="wall_top" type="box" pos="256 516 0" size="266 10 20" contype="2" conaffinity="2"/>

    <body name="goal" mocap="true" pos="256 256 -19">
      <geom name="goal_bar" type="box" pos="0 15 0" size="60 15 0.5" contype="0" conaffinity="0"
            rgba="0.56 0.93 0.56 1"/>
      <geom name="goal_stem" type="box" pos="0 75 0" size="15 45 0.5" contype="0" conaffinity="0"
            rgba="0.56 0.93 0.56 1"/>
    </body>

    <body name="block" pos="0 0 0">
      <joint name="block_x" type="slide" axis="1 0 0"/>
      <joint name="block_y" type="slide" axis="0 1 0"/>
      <joint name="block_theta" type="hinge" axis="0 0 1"/>
      <!-- mass 1 split by area: bar 3600/6300, stem 2700/6300 -->
      <geom name="block_bar" type="box" pos="0 15 0" size="60 15 20" mass="0.5714285714285714"
            contype="1" conaffinity="3" rgba="0.47 0.53 0.6 1"/>
      <geom name="block_stem" type="box" pos="0 75 0" size="15 45 20" mass="0.42857142857142855"
            contype="1" conaffinity="3" rgba="0.47 0.53 0.6 1"/>
    </body>

    <body name="agent" pos="0 0 0">
      <joint name="agent_x" type="slide" axis="1 0 0"/>
      <joint name="agent_y" type="slide" axis="0 1 0"/>
      <geom name="agent" type="sphere" size="15" mass="1000" contype="1" conaffinity="1"
            rgba="0.25 0.41 0.88 1"/>
    </body>
  </worldbody>
</mujoco>
