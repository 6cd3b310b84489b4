<!-- Kitchen for selfgad (the Franka Kitchen benchmark scene, simplified to
     boxes, with a floating parallel gripper instead of a Franka arm), in metres. The
     gripper is models/floating_gripper_*.xml. The counter top is at z = 1.56, so the
     kettle's body origin rests at z = 1.62 as in the original scene, and the kettle's
     start (bottom-left burner) and goal (top-left burner) are the original coordinates.
     Joint names are the sub-task names; joint ranges are the original scene's:
     burner knobs [-1.57, 0] rad, light switch [-0.7, 0] rad, slide cabinet [0, 0.44] m,
     hinge cabinet (its right door) [0, 1.57] rad, microwave door [-2.094, 0] rad. Every
     hinge is vertical, so the gripper (fingers down) works them all the same way: it cages
     a vertical fin, lever or handle bar between its fingers and moves it along its arc.
     Door handles stand 0.09 m off their door on a post at their lower end, so the palm
     (0.06 m each side of the grip point) clears the door and the fingers grip above the
     post. Articulated parts sit a few millimetres clear of the fixtures they hang on, so
     only the gripper's contacts move them. -->
<mujoco model="kitchen">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.005" gravity="0 0 -9.81" iterations="30" tolerance="1e-8"/>
  <default>
    <geom condim="3" friction="1 0.005 0.0001" solref="0.01 1" solimp="0.95 0.99 0.001" density="500"/>
    <joint damping="0" armature="0"/>
    <!-- Collision filter: fixtures (contype 2) and articulated parts (contype 4) touch
         the gripper and the kettle (contype 1), never each other. -->
    <default class="fixture">
      <geom type="box" contype="2" conaffinity="1" rgba="0.85 0.85 0.82 1"/>
    </default>
    <default class="part">
      <geom type="box" contype="4" conaffinity="1" rgba="0.55 0.6 0.7 1"/>
    </default>
    <default class="handle">
      <geom type="box" contype="4" conaffinity="1" friction="1.2 0.01 0.0001" rgba="0.15 0.15 0.15 1"/>
    </default>
    <default class="visual">
      <geom contype="0" conaffinity="0" density="0"/>
    </default>
  </default>
  <worldbody>
    <light pos="0 0.3 3.2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="3 3 0.1" contype="0" conaffinity="0"/>
    <geom name="counter" class="fixture" pos="-0.2 0.55 1.535" size="0.6 0.45 0.025"
          friction="0.25 0.005 0.0001"/>
    <geom name="bottom_left_burner" class="visual" type="cylinder" pos="-0.269 0.35 1.5605"
          size="0.08 0.0005" rgba="0.2 0.2 0.2 1"/>
    <geom name="top_left_burner" class="visual" type="cylinder" pos="-0.23 0.75 1.5605"
          size="0.08 0.0005" rgba="0.2 0.2 0.2 1"/>

    <!-- Burner knobs: a base turning 1 mm above the counter and a radial fin (r 0.015 to
         0.065 m, initially along -y). -->
    <body name="bottom_burner" pos="0 0.30 1.56">
      <joint name="bottom_burner" type="hinge" axis="0 0 1" range="-1.57 0" damping="0.05"
             armature="0.0005" frictionloss="0.005"/>
      <geom name="bottom_burner_base" class="part" type="cylinder" pos="0 0 0.0205" size="0.02 0.0195"/>
      <geom name="bottom_burner_fin" class="part" pos="0 -0.04 0.0275" size="0.005 0.025 0.0125"/>
      <site name="bottom_burner_grasp" pos="0 -0.045 0.03" size="0.003"/>
    </body>
    <body name="top_burner" pos="0.15 0.30 1.56">
      <joint name="top_burner" type="hinge" axis="0 0 1" range="-1.57 0" damping="0.05"
             armature="0.0005" frictionloss="0.005"/>
      <geom name="top_burner_base" class="part" type="cylinder" pos="0 0 0.0205" size="0.02 0.0195"/>
      <geom name="top_burner_fin" class="part" pos="0 -0.04 0.0275" size="0.005 0.025 0.0125"/>
      <site name="top_burner_grasp" pos="0 -0.045 0.03" size="0.003"/>
    </body>

    <!-- Light switch: a lever (0.1 m, initially along -y) on a post. -->
    <geom name="light_post" class="fixture" pos="0.30 0.62 1.6125" size="0.015 0.015 0.0525"/>
    <body name="light_switch" pos="0.30 0.62 1.685">
      <joint name="light_switch" type="hinge" axis="0 0 1" range="-0.7 0" damping="0.05"
             armature="0.001" frictionloss="0.005"/>
      <geom name="light_lever" class="part" pos="0 -0.05 0" size="0.008 0.05 0.015"/>
      <site name="light_switch_grasp" pos="0 -0.08 0" size="0.003"/>
    </body>

    <!-- Microwave: a box on the counter; its door hinges on the left edge of the front
         face and opens towards the robot (negative angles). -->
    <geom name="microwave" class="fixture" pos="-0.60 0.56 1.685" size="0.15 0.145 0.125"/>
    <body name="microwave" pos="-0.75 0.40 1.685">
      <joint name="microwave" type="hinge" axis="0 0 1" range="-2.094 0" damping="0.5"
             frictionloss="0.05"/>
      <geom name="microwave_door" class="part" pos="0.15 0 0" size="0.145 0.01 0.12"/>
      <geom name="microwave_handle_post" class="handle" pos="0.27 -0.045 -0.0575" size="0.01 0.035 0.0075"/>
      <geom name="microwave_handle" class="handle" pos="0.27 -0.09 -0.025" size="0.01 0.01 0.04"/>
      <site name="microwave_grasp" pos="0.27 -0.09 -0.01" size="0.003"/>
    </body>

    <!-- Wall cabinets over the back of the counter (bottom at z = 1.95). -->
    <geom name="slide_cabinet" class="fixture" pos="-0.55 0.83 2.10" size="0.2 0.12 0.15"/>
    <body name="slide_cabinet" pos="-0.55 0.69 2.10">
      <joint name="slide_cabinet" type="slide" axis="1 0 0" range="0 0.44" damping="3"
             frictionloss="0.05"/>
      <geom name="slide_door" class="part" size="0.15 0.01 0.15"/>
      <geom name="slide_handle_post" class="handle" pos="-0.11 -0.04 -0.0625" size="0.01 0.03 0.0075"/>
      <geom name="slide_handle" class="handle" pos="-0.11 -0.08 -0.03" size="0.01 0.01 0.04"/>
      <site name="slide_cabinet_grasp" pos="-0.11 -0.08 -0.015" size="0.003"/>
    </body>
    <geom name="hinge_cabinet" class="fixture" pos="0.325 0.83 2.10" size="0.175 0.12 0.15"/>
    <body name="hinge_cabinet" pos="0.50 0.69 2.10">
      <joint name="hinge_cabinet" type="hinge" axis="0 0 1" range="0 1.57" damping="0.5"
             frictionloss="0.05"/>
      <geom name="hinge_door" class="part" pos="-0.175 0 0" size="0.17 0.01 0.15"/>
      <geom name="hinge_handle_post" class="handle" pos="-0.32 -0.045 -0.0625" size="0.01 0.035 0.0075"/>
      <geom name="hinge_handle" class="handle" pos="-0.32 -0.09 -0.03" size="0.01 0.01 0.04"/>
      <site name="hinge_cabinet_grasp" pos="-0.32 -0.09 -0.015" size="0.003"/>
    </body>

    <!-- Kettle: a free box (origin at its centre, 0.06 m above its bottom) with a handle
         bar along x on two posts. -->
    <body name="kettle" pos="-0.269 0.35 1.62">
      <freejoint name="kettle"/>
      <geom name="kettle_body" class="part" contype="1" size="0.07 0.07 0.06" density="200"
            friction="0.25 0.005 0.0001" rgba="0.7 0.2 0.2 1"/>
      <geom name="kettle_post_a" class="handle" contype="1" pos="-0.04 0 0.0875" size="0.0075 0.0075 0.0275"/>
      <geom name="kettle_post_b" class="handle" contype="1" pos="0.04 0 0.0875" size="0.0075 0.0075 0.0275"/>
      <geom name="kettle_handle" class="handle" contype="1" pos="0 0 0.1225" size="0.05 0.0075 0.0075"/>
      <site name="kettle_grasp" pos="0 0 0.1225" size="0.003"/>
    </body>

    <body name="kettle_goal" mocap="true" pos="-0.23 0.75 1.5615">
      <geom name="kettle_goal" class="visual" type="cylinder" size="0.03 0.0005" rgba="0.1 0.8 0.1 1"/>
    </body>

    <include file="floating_gripper_body.xml"/>
  </worldbody>
  <include file="floating_gripper_actuators.xml"/>
</mujoco>
