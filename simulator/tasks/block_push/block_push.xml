<!-- BlockPush for selfgad (Diffusion Policy's multimodal block pushing, after IBC), in
     metres, top-down and gravity-free like PushT: a kinematic disk pusher and two 4 cm
     blocks that are quasi-static (the task zeroes their velocity every physics step, the
     effect of high table friction). Pusher-block and block-block contacts have friction.
     Table friction also resists a block's turning: the hinge's armature brings its
     rotational inertia to m r^2 with r = 0.0283 m, its half-diagonal (0.1 kg x 8.0e-4 m^2
     = 8.0e-5 kg m^2, of which 2.67e-5 is the box's own), the ratio of turning to sliding
     resistance of a block resting on its four corners. Without it a push 2 mm off the
     centre line turned a block by 1.26 rad within 16 cm and slid it off the pusher.
     The target zones are visual only. -->
<mujoco model="block_push">
  <compiler angle="radian"/>
  <option timestep="0.01" gravity="0 0 0" integrator="Euler"/>
  <default>
    <geom condim="3" friction="0.5 0.005 0.0001" solref="0.02 1" solimp="0.95 0.99 0.001"/>
    <joint damping="0" armature="0" limited="false"/>
  </default>
  <worldbody>
    <light pos="0.35 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" pos="0.35 0 -0.02" size="0.4 0.45 0.01" contype="0"
          conaffinity="0" rgba="0.9 0.9 0.9 1"/>
    <body name="target" mocap="true" pos="0.5 -0.15 -0.019">
      <geom name="target" type="box" size="0.03 0.03 0.0005" contype="0" conaffinity="0"
            rgba="0.9 0.3 0.3 0.6"/>
    </body>
    <body name="target2" mocap="true" pos="0.5 0.15 -0.019">
      <geom name="target2" type="box" size="0.03 0.03 0.0005" contype="0" conaffinity="0"
            rgba="0.3 0.3 0.9 0.6"/>
    </body>
    <body name="block" pos="0 0 0">
      <joint name="block_x" type="slide" axis="1 0 0"/>
      <joint name="block_y" type="slide" axis="0 1 0"/>
      <joint name="block_theta" type="hinge" axis="0 0 1" armature="5.3e-5"/>
      <geom name="block" type="box" size="0.02 0.02 0.02" mass="0.1" rgba="0.9 0.2 0.2 1"/>
    </body>
    <body name="block2" pos="0 0 0">
      <joint name="block2_x" type="slide" axis="1 0 0"/>
      <joint name="block2_y" type="slide" axis="0 1 0"/>
      <joint name="block2_theta" type="hinge" axis="0 0 1" armature="5.3e-5"/>
      <geom name="block2" type="box" size="0.02 0.02 0.02" mass="0.1" rgba="0.2 0.2 0.9 1"/>
    </body>
    <body name="pusher" pos="0 0 0">
      <joint name="pusher_x" type="slide" axis="1 0 0"/>
      <joint name="pusher_y" type="slide" axis="0 1 0"/>
      <geom name="pusher" type="sphere" size="0.0125" mass="100" rgba="0.3 0.3 0.3 1"/>
    </body>
  </worldbody>
</mujoco>
